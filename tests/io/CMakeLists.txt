# Mission products (issue 27): label parsers and products; ingest through the pipeline and the binary.
rovernav_test(io_test SOURCES pds_product_test.cpp parser_bounds_test.cpp orbital_image_test.cpp
  DEPS rovernav_io rovernav_geometry rovernav_test_common nlohmann_json::nlohmann_json)
if(TARGET rovernav_pipeline AND TARGET rovernav)
  rovernav_test(pds_ingest_test SOURCES pds_ingest_test.cpp
    DEPS rovernav_pipeline rovernav_test_common nlohmann_json::nlohmann_json)
  rovernav_test_uses_std_regex(pds_ingest_test)
endif()
