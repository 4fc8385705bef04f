rovernav_module(core
  SOURCES sha256.cpp progress.cpp file_util.cpp config_json.cpp
  PUBLIC_DEPS Eigen3::Eigen nlohmann_json::nlohmann_json)
