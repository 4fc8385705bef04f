# Writes OUTPUT, a C++ file defining FUNCTION() (declared in HEADER): name -> text of every
# JSON_DIR/NAME.json, embedded so that the binary needs no path at run time.
file(GLOB json_files ${JSON_DIR}/*.json)
list(SORT json_files)
set(body "")
foreach(file IN LISTS json_files)
  get_filename_component(name ${file} NAME_WE)
  file(READ ${file} text)
  string(APPEND body "      {\"${name}\", R\"rovernav_json(${text})rovernav_json\"},\n")
endforeach()
file(WRITE ${OUTPUT}.tmp "// Generated from ${JSON_DIR}/*.json by src/pipeline/embed_json.cmake. Do not edit.\n#include \"${HEADER}\"\n\nnamespace rovernav::pipeline {\n\nconst std::vector<std::pair<std::string, std::string>>& ${FUNCTION}() {\n  static const std::vector<std::pair<std::string, std::string>> texts = {\n${body}  };\n  return texts;\n}\n\n}  // namespace rovernav::pipeline\n")
file(COPY_FILE ${OUTPUT}.tmp ${OUTPUT} ONLY_IF_DIFFERENT)
