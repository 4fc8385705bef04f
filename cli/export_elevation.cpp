// rovernav export elevation: the mosaic of a traverse's stored elevation maps as a GeoTIFF (docs/cli.md).
#include <cstdio>

#include "commands.h"
#include "pipeline/exports.h"

namespace rovernav::cli {

Command RegisterExportElevationCommand(CLI::App& root, const GlobalOptions& global) {
  auto o = std::make_shared<pipeline::ElevationExportOptions>();
  CLI::App* app = SubcommandGroup(root, "export", "Write stored results in other formats")
                      ->add_subcommand("elevation", "Mosaic of the stored elevation maps as a GeoTIFF in the site's CRS");
  app->add_option("--out", o->out_path, "Output FILE.tif")->required();
  app->add_option("--traverse", o->traverse, "Traverse name (default: the store's only traverse)");
  app->add_option("--rig", o->rig, "Only this rig's elevation maps (default: all)");
  return {app, [o, &global] {
            store::Store store(global.store_path, store::OpenMode::kReadOnly);
            const pipeline::ElevationExport e = pipeline::ExportElevation(store, *o);
            std::printf("elevation: %d maps, %dx%d cells of %.3f m (%d filled): %s\n", e.maps, e.cols, e.rows,
                        e.cell_size_m, e.filled_cells, o->out_path.c_str());
            return 0;
          }};
}

}  // namespace rovernav::cli
