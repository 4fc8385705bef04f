// The source of the precompiled-header targets (cmake/RovernavModule.cmake, rovernav_use_pch):
// CMake compiles the shared header with this file's flags; it holds no code of its own.
