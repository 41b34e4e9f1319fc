#include "control/reference/record_file.hpp"

#include <filesystem>

#include "config/diagnostic.hpp"
#include "control/reference/at2_loader.hpp"
#include "control/reference/reference_csv.hpp"
#include "control/reference/rpc3_loader.hpp"

namespace shake::control {
namespace {

bool is_csv(const std::string& path) {
  const auto ext = std::filesystem::path(path).extension().string();
  return ext == ".csv" || ext == ".CSV";
}

}  // namespace

bool holds_channels(const std::string& path) {
  return is_csv(path) || is_rpc3_file(path);
}

RecordSet load_record_file(const std::string& path) {
  if (is_csv(path)) return load_reference_csv(path);
  if (is_rpc3_file(path)) return load_rpc3(path);
  RecordSet records{to_record(load_at2(path))};
  records.back().channel = std::filesystem::path(path).filename().string();
  return records;
}

Record load_record_channel(const std::string& path, const std::string& column,
                           const std::string& channel) {
  if (is_rpc3_file(path)) return select_rpc3_channel(load_rpc3_file(path), path, column, channel);
  if (!is_csv(path)) return to_record(load_at2(path));
  const std::string name = column.empty() ? channel : column;
  for (auto& candidate : load_reference_csv(path)) {
    if (candidate.channel == name) return std::move(candidate);
  }
  throw config::InputError(
      config::Diagnostic{path, 0, 0, name, "no such column in the reference CSV"});
}

}  // namespace shake::control
