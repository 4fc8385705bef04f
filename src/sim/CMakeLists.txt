# Mars-analog scene simulator: terrain, rocks (Golombek & Rapp), rendering, orbital GeoTIFFs, truth.
rovernav_module(sim
  SOURCES noise.cpp sim_options.cpp rocks.cpp terrain.cpp renderer.cpp sensor.cpp path.cpp orbital.cpp
          simulator.cpp realism.cpp cahv_eye.cpp
  PUBLIC_DEPS rovernav_geometry ${OpenCV_LIBS}
  PRIVATE_DEPS rovernav_core rovernav_io nlohmann_json::nlohmann_json Threads::Threads)
