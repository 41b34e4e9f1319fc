// The emulated rig's file (config/comedi-emulated.yaml), for tests that write it elsewhere.
#pragma once

#include <fstream>
#include <sstream>
#include <string>

namespace shake::test {

inline std::string emulated_rig_path() {
  return std::string(SHAKE_SOURCE_DIR) + "/config/comedi-emulated.yaml";
}

/// Its text with its calibration files (beside it, config/calibration/) named by absolute
/// path, so that it can be written to another folder.
inline std::string emulated_rig_text_elsewhere() {
  std::ifstream in(emulated_rig_path());
  std::stringstream s;
  s << in.rdbuf();
  std::string text = s.str();
  const std::string relative = "calibration: calibration/";
  const std::string absolute =
      "calibration: " + std::string(SHAKE_SOURCE_DIR) + "/config/calibration/";
  for (auto at = text.find(relative); at != std::string::npos; at = text.find(relative, at)) {
    text.replace(at, relative.size(), absolute);
  }
  return text;
}

}  // namespace shake::test
