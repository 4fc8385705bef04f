// rovernav export costmap: the final hazard map as map.yaml + map.pgm, GeoTIFF and PNG (docs/cli.md).
#include <cstdio>

#include "commands.h"
#include "pipeline/exports.h"
#include "pipeline/hazard_stage.h"

namespace rovernav::cli {

Command RegisterExportCostmapCommand(CLI::App& root, const GlobalOptions& global) {
  auto o = std::make_shared<pipeline::CostmapExportOptions>();
  CLI::App* app = SubcommandGroup(root, "export", "Write stored results in other formats")
                      ->add_subcommand("costmap", "Final obstacle map: Nav2 map.yaml + map.pgm, GeoTIFF, Figure-4 PNG");
  app->add_option("--out", o->out_dir, "Output directory")->required();
  app->add_option("--traverse", o->traverse, "Traverse name (default: the store's only traverse)");
  app->add_option("--rig", o->rig, "Rig of the hazard run")->capture_default_str();
  app->add_option("--free-threshold", o->free_threshold, "map.pgm: observed cells with p below this are free")
      ->capture_default_str();
  return {app, [o, &global] {
            store::Store store(global.store_path, store::OpenMode::kReadOnly);
            const pipeline::CostmapExport e = pipeline::ExportCostmap(store, *o);
            if (e.depth_source != pipeline::kDepthFromStereo) {
              std::fprintf(stderr, "warning: depths from %s\n", pipeline::DescribeDepthSource(e.depth_source).c_str());
            }
            std::printf("costmap %dx%d cells, %d obstacle cells: %s, %s, %s, %s\n", e.width_cells, e.height_cells,
                        e.obstacle_cells, e.yaml_path.c_str(), e.pgm_path.c_str(), e.geotiff_path.c_str(),
                        e.png_path.c_str());
            return 0;
          }};
}

}  // namespace rovernav::cli
