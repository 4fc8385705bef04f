// rovernav export model: a stored ROI model as a JSON file (pipeline/roi_model.h), the form of the
// models the project ships in datasets/models/ (scripts/make-models writes them with it).
#include <cstdio>
#include <filesystem>

#include "commands.h"
#include "core/error.h"
#include "core/file_util.h"
#include "pipeline/roi_model.h"

namespace rovernav::cli {

Command RegisterExportModelCommand(CLI::App& root, const GlobalOptions& global) {
  struct Options {
    std::string side;
    std::string name = pipeline::RoiModelChoice{}.name;
    std::string out_path;
  };
  auto o = std::make_shared<Options>();
  CLI::App* app = SubcommandGroup(root, "export", "Write stored results in other formats")
                      ->add_subcommand("model", "A stored ROI model (training vectors, PCA basis, provenance) as JSON");
  app->add_option("--side", o->side, "orbital or rover")->required()->check(CLI::IsMember({"orbital", "rover"}));
  app->add_option("--model", o->name, "Model name in the store")->capture_default_str();
  app->add_option("--out", o->out_path, "Output FILE.json")->required();
  return {app, [o, &global] {
            const std::filesystem::path out = o->out_path;
            const std::filesystem::path parent = out.has_parent_path() ? out.parent_path() : ".";
            if (!std::filesystem::is_directory(parent))
              throw InputError(o->out_path + ": no such directory " + parent.string());
            store::Store store(global.store_path, store::OpenMode::kReadOnly);
            const nlohmann::json file = pipeline::ExportRoiModel(store, o->side, o->name);
            WriteFileAtomic(out, file.dump() + "\n");
            std::printf("%s model '%s' (%s, k = %d, %zu training vectors): %s\n", o->side.c_str(), o->name.c_str(),
                        file["feature_set"].get<std::string>().c_str(), file["k"].get<int>(),
                        file["model"]["labels"].size(), o->out_path.c_str());
            return 0;
          }};
}

}  // namespace rovernav::cli
