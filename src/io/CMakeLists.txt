# Input and output formats: traverse manifests, image decoding, GDAL rasters. No algorithms.
rovernav_module(io
  SOURCES traverse_manifest.cpp image_decode.cpp raster.cpp kitti_sequence.cpp
  PUBLIC_DEPS rovernav_geometry ${OpenCV_LIBS}
  PRIVATE_DEPS rovernav_core GDAL::GDAL nlohmann_json::nlohmann_json)
target_sources(rovernav_io PRIVATE geotiff.cpp orbital_image.cpp)
# Mission products: PDS3 (ODL) and VICAR labels, PDS4 XML labels (libxml2), raw-image JSON
# metadata (docs/formats.md).
target_sources(rovernav_io PRIVATE pds_label.cpp vicar_label.cpp pds4_label.cpp pds_product.cpp)
target_link_libraries(rovernav_io PRIVATE LibXml2::LibXml2)
