// The operator protocol's one definition: every command once, with its fields and their types
// and ranges, the states it is allowed in, who may send it, whether it moves the table, where
// it runs, and its help text.
//
// Everything else is made from this table: request validation and the typed requests
// (parse_request.hpp), the daemon's permission and state guards, shakectl's subcommands and
// usage, and the protocol table of docs/protocol.md (checked by a test against
// markdown_table()).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "daemon/protocol/states.hpp"

namespace shake::protocol {

enum class Command : std::uint8_t {
  Status,
  Subscribe,
  Monitor,
  Hydraulics,
  Set,
  Identify,
  Play,
  Iterate,
  Campaign,
  Stop,
  Abort,
  Reset,
  SaveFrf,
  LoadFrf,
  LoadReference,
  Valve,
  Friction,
};
inline constexpr int kCommandCount = 17;

/// `valve`'s bounds: a wrong polarity at these moves a table millimetres, not into its stops.
inline constexpr double kMaxOpenLoopOffset = 0.05;
inline constexpr double kMaxOpenLoopSeconds = 2.0;
inline constexpr double kDefaultOpenLoopSeconds = 0.5;

enum class FieldType : std::uint8_t {
  String,
  Path,  ///< a file or folder the daemon opens with the peer's rights; shakectl makes it absolute
  Number,
  Integer,
  Boolean,
  StringList,
};
const char* field_type_name(FieldType t);  ///< "a string", "an integer", ...

/// One allowed value of a String field. A choice may narrow the states the command is allowed
/// in (`hydraulics on` needs what `hydraulics off` does not).
struct Choice {
  const char* value;
  StateSet allowed{};           ///< empty: the command's own
  const char* needs = nullptr;  ///< what to do first, when refused (nullptr: the command's)
};

/// Inclusive bounds unless marked open. Integers are checked before they are narrowed.
struct Range {
  double min;
  double max;
  bool min_open = false;
  bool max_open = false;
  [[nodiscard]] bool holds(double v) const {
    return (min_open ? v > min : v >= min) && (max_open ? v < max : v <= max);
  }
  [[nodiscard]] std::string describe() const;  ///< "(0, 2]"
};

struct FieldSpec {
  const char* name;
  FieldType type;
  bool required;
  const char* help;
  std::vector<Choice> choices{};  ///< String fields: the allowed values (empty: any)
  std::optional<Range> range{};   ///< Number and Integer fields
  // How shakectl spells it: a positional argument (index), or --<cli> (default: the name with
  // '-' for '_'); `cli_sets` names a field that a Boolean option's value goes to
  // (`campaign --resume DIR` is resume: true, out: DIR).
  int positional = -1;
  const char* cli = nullptr;
  const char* metavar = nullptr;
  const char* cli_sets = nullptr;
  /// Required unless this Boolean field is true (`reference` unless `resume`).
  const char* required_unless = nullptr;
  /// May not be given together with these fields.
  std::vector<const char*> excludes{};
};

enum class Access : std::uint8_t {
  Anyone,       ///< every connected client (status; stop and abort, as anyone may hit an e-stop)
  MotionUsers,  ///< root, daemon.motion_users, members of daemon.motion_groups
};

enum class Execution : std::uint8_t {
  Immediate,  ///< answered on the socket thread at once (never waits on another thread)
  Files,      ///< file work on the daemon's file thread, with the peer's rights; reply later
  Job,        ///< the job thread (one at a time); reply when the job ends
};

struct CommandSpec {
  Command id;
  const char* name;
  const char* help;
  Access access;
  bool moves_table;
  Execution execution;
  StateSet allowed;
  const char* needs;  ///< what the operator has to do first, for a refusal
  std::vector<FieldSpec> fields;
  const char* reply;  ///< what the reply holds (docs/protocol.md, shakectl help)

  [[nodiscard]] const FieldSpec* field(std::string_view name) const;
};

/// Every command, in Command order.
std::span<const CommandSpec> command_table();
const CommandSpec& spec_of(Command c);
const CommandSpec* find_command(std::string_view name);
std::vector<std::string> command_names();

/// The protocol table of docs/protocol.md (GitHub markdown), made from the table.
std::string markdown_table();

}  // namespace shake::protocol
