// docs/configuration.md's reference tables, made from the readers themselves: the shipped rigs
// are loaded with a KeySchema (key_schema.hpp), their keys merged by path in reading order,
// one Markdown table per top-level section. `shakectl config-reference` prints them; a test
// checks that the page holds exactly them.
#pragma once

#include <string>
#include <vector>

#include "config/key_schema.hpp"

namespace shake::config {

/// A rig file's text and the name the reference gives it.
struct RigText {
  std::string name;
  std::string text;
};

/// config/sim.yaml, sim-bare.yaml, sim-flexible.yaml, sim-6dof.yaml, sim-array4.yaml, comedi-example.yaml and
/// comedi-emulated.yaml as they were when CMake last ran (built in: no file is read).
const std::vector<RigText>& shipped_rig_texts();

/// What the reference loads: the shipped rigs, sim.yaml with one fault scheduled in place of
/// its empty `backend.sim.faults` (no shipped rig has one, and a list's keys are only read
/// from its items).
std::vector<RigText> reference_rigs();

/// One row of the reference: a key as every rig read it.
struct ReferenceKey {
  std::string path;
  KeyKind kind = KeyKind::Number;
  std::string range;  ///< "range or choices", as printed
  std::string required;
  std::string default_text;  ///< as printed; empty for a required key and a section
};

/// Loads each rig with a KeySchema and merges the keys by path: in reading order, a key one
/// rig reads and another does not after the key read before it. A default that differs
/// between rigs (one derived from the rest of the rig) says so, with each rig's value. Throws
/// InputError when a rig does not load, std::logic_error when one path is read as two kinds.
std::vector<ReferenceKey> reference_keys(const std::vector<RigText>& rigs);

/// The keys as Markdown: per top-level section a heading and a table of key | type | range or
/// choices | required | default.
std::string reference_markdown(const std::vector<ReferenceKey>& keys);

/// reference_markdown(reference_keys(reference_rigs())): what docs/configuration.md holds
/// between its config-reference markers.
std::string config_reference_markdown();

/// The name of a kind in the type column ("number", "[x, y, z]", "one of", ...).
const char* key_kind_name(KeyKind kind);

}  // namespace shake::config
