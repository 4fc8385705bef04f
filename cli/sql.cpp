// rovernav sql "SELECT ...": read-only queries on the store, as a table, CSV or JSON.
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "core/error.h"
#include "store/query.h"
#include "store/store.h"

namespace rovernav::cli {
namespace {

std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

void PrintTable(const store::QueryResult& result) {
  std::vector<std::size_t> widths;
  for (const std::string& column : result.columns) widths.push_back(column.size());
  for (const auto& row : result.rows) {
    for (std::size_t c = 0; c < row.size(); ++c) widths[c] = std::max(widths[c], row[c].text.size());
  }
  auto print_row = [&](const std::vector<std::string>& cells) {
    for (std::size_t c = 0; c < cells.size(); ++c) {
      std::printf("%s%-*s", c ? " | " : "", static_cast<int>(widths[c]), cells[c].c_str());
    }
    std::printf("\n");
  };
  print_row(result.columns);
  std::vector<std::string> rule;
  for (std::size_t width : widths) rule.push_back(std::string(width, '-'));
  print_row(rule);
  for (const auto& row : result.rows) {
    std::vector<std::string> cells;
    for (const auto& cell : row) cells.push_back(cell.text);
    print_row(cells);
  }
  std::printf("(%zu row%s)\n", result.rows.size(), result.rows.size() == 1 ? "" : "s");
}

}  // namespace

Command RegisterSqlCommand(CLI::App& root, const GlobalOptions& global) {
  struct Options {
    std::string query;
    bool csv = false;
    bool json = false;
  };
  auto options = std::make_shared<Options>();
  CLI::App* app = root.add_subcommand("sql", "Run one read-only SQL statement on the store and print the rows");
  app->add_option("QUERY", options->query, "SQL (SELECT, WITH, read-only PRAGMA)")->required();
  auto* csv = app->add_flag("--csv", options->csv, "Print CSV");
  app->add_flag("--json", options->json, "Print a JSON array of row objects")->excludes(csv);
  return {app, [options, &global] {
            if (!store::StoreExists(global.store_path)) throw InputError(global.store_path + ": no such store");
            store::Store store(global.store_path, store::OpenMode::kReadOnly);
            const store::QueryResult result = store::RunReadOnlyQuery(store.db(), options->query);
            if (options->json) {
              // Keys in column order, as the table and CSV print them.
              nlohmann::ordered_json rows = nlohmann::ordered_json::array();
              for (const auto& row : result.rows) {
                nlohmann::ordered_json object = nlohmann::ordered_json::object();
                for (std::size_t c = 0; c < row.size(); ++c) {
                  const auto& cell = row[c];
                  if (cell.type == "INTEGER") {
                    object[result.columns[c]] = std::stoll(cell.text);
                  } else if (cell.type == "REAL") {
                    object[result.columns[c]] = std::stod(cell.text);
                  } else if (cell.type == "NULL") {
                    object[result.columns[c]] = nullptr;
                  } else {
                    object[result.columns[c]] = cell.text;
                  }
                }
                rows.push_back(std::move(object));
              }
              std::printf("%s\n", rows.dump().c_str());
            } else if (options->csv) {
              for (std::size_t c = 0; c < result.columns.size(); ++c) {
                std::printf("%s%s", c ? "," : "", CsvField(result.columns[c]).c_str());
              }
              std::printf("\n");
              for (const auto& row : result.rows) {
                for (std::size_t c = 0; c < row.size(); ++c) std::printf("%s%s", c ? "," : "", CsvField(row[c].text).c_str());
                std::printf("\n");
              }
            } else {
              PrintTable(result);
            }
            return 0;
          }};
}

}  // namespace rovernav::cli
