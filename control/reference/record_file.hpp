// A record file of any format the project reads, chosen by its extension: a reference CSV
// (.csv), an MTS RPC III time history (.rsp, .drv, .tim), else a PEER AT2 record.
#pragma once

#include <string>

#include "control/reference/reference.hpp"

namespace shake::control {

/// True for the formats that hold several channels (CSV, RPC III): `FILE:COLUMN` picks one.
bool holds_channels(const std::string& path);

/// Every channel of the file (an AT2 file: one, named after the file).
RecordSet load_record_file(const std::string& path);

/// One channel of the file for rig channel `channel`: `column` names it (a CSV column; an RPC
/// III DESC or 1-based index); empty: the column named `channel` (or an RPC III file's only
/// one); an AT2 file has one. Throws config::InputError naming the file and the channels.
Record load_record_channel(const std::string& path, const std::string& column,
                           const std::string& channel);

}  // namespace shake::control
