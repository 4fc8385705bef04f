#pragma once
// The papers the stages follow, as the help text names them: by title and authors (code and docs
// cite them by section).
#include <string>

namespace rovernav::cli {

inline const std::string kSpartanPaper =
    "SPARTAN: vision-based autonomous navigation system for fast traversal planetary rovers, Aviles, "
    "Lourakis, Lentaris et al.";
inline const std::string kObstaclePaper = "Vision-based obstacle detection for planetary rovers";
inline const std::string kRoiPaper =
    "Extraction of common regions of interest from orbital and rover (ground) acquired imagery";

}  // namespace rovernav::cli
