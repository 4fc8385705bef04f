#pragma once
// One line per subcommand; main.cpp registers them in this order (the order of --help).
#include "command.h"

namespace rovernav::cli {

Command RegisterIngestCommand(CLI::App& root, const GlobalOptions& global);
Command RegisterIngestOrbitalCommand(CLI::App& root, const GlobalOptions& global);
Command RegisterInfoCommand(CLI::App& root, const GlobalOptions& global);
Command RegisterSqlCommand(CLI::App& root, const GlobalOptions& global);
Command RegisterReplayCommand(CLI::App& root, const GlobalOptions& global);
Command RegisterSimulateCommand(CLI::App& root, const GlobalOptions& global);
Command RegisterEvalStereoCommand(CLI::App& root, const GlobalOptions& global);
Command RegisterVoCommand(CLI::App& root, const GlobalOptions& global);
Command RegisterEvalVoCommand(CLI::App& root, const GlobalOptions& global);
Command RegisterMapCommand(CLI::App& root, const GlobalOptions& global);
Command RegisterEvalMapCommand(CLI::App& root, const GlobalOptions& global);
Command RegisterHazardCommand(CLI::App& root, const GlobalOptions& global);
Command RegisterEvalHazardCommand(CLI::App& root, const GlobalOptions& global);
Command RegisterExportCostmapCommand(CLI::App& root, const GlobalOptions& global);
Command RegisterExportElevationCommand(CLI::App& root, const GlobalOptions& global);
Command RegisterExportGpkgCommand(CLI::App& root, const GlobalOptions& global);
Command RegisterExportMmgisCommand(CLI::App& root, const GlobalOptions& global);
Command RegisterExportKmlCommand(CLI::App& root, const GlobalOptions& global);
Command RegisterExportModelCommand(CLI::App& root, const GlobalOptions& global);
Command RegisterLocalizeCommand(CLI::App& root, const GlobalOptions& global);
Command RegisterEvalLocalizeCommand(CLI::App& root, const GlobalOptions& global);
Command RegisterRoiCommand(CLI::App& root, const GlobalOptions& global);
Command RegisterEvalRoiCommand(CLI::App& root, const GlobalOptions& global);
Command RegisterEvalRockMasksCommand(CLI::App& root, const GlobalOptions& global);
Command RegisterReportCommand(CLI::App& root, const GlobalOptions& global);
Command RegisterBatchCommand(CLI::App& root, const GlobalOptions& global);

inline constexpr CommandFactory kCommandFactories[] = {
    RegisterIngestCommand,
    RegisterIngestOrbitalCommand,
    RegisterInfoCommand,
    RegisterSqlCommand,
    RegisterReplayCommand,
    RegisterSimulateCommand,
    RegisterEvalStereoCommand,
    RegisterVoCommand,
    RegisterEvalVoCommand,
    RegisterMapCommand,
    RegisterEvalMapCommand,
    RegisterHazardCommand,
    RegisterEvalHazardCommand,
    RegisterExportCostmapCommand,
    RegisterExportElevationCommand,
    RegisterExportGpkgCommand,
    RegisterExportMmgisCommand,
    RegisterExportKmlCommand,
    RegisterExportModelCommand,
    RegisterLocalizeCommand,
    RegisterEvalLocalizeCommand,
    RegisterRoiCommand,
    RegisterEvalRoiCommand,
    RegisterEvalRockMasksCommand,
    RegisterReportCommand,
    RegisterBatchCommand,
};

}  // namespace rovernav::cli
