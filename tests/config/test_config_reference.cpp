// The configuration reference made from the readers: the key schema they record, the tables
// made of it, and docs/configuration.md, which must hold exactly those tables and say what
// every key in them means.
#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>

#include "config/config_reference.hpp"
#include "config/config_text.hpp"
#include "config/key_schema.hpp"
#include "config/load.hpp"
#include "config/read_sections.hpp"

namespace shake::config::config_reference_test {
namespace {

using shake::test::read_text;
using shake::test::replace_once;
using shake::test::shipped_config_path;

const char* const kShipped[] = {
    "sim.yaml",        "sim-bare.yaml",       "sim-flexible.yaml",   "sim-6dof.yaml",
    "sim-array4.yaml", "comedi-example.yaml", "comedi-emulated.yaml"};

std::string docs_page() {
  return read_text(std::string(SHAKE_SOURCE_DIR) + "/docs/configuration.md");
}

/// What docs/configuration.md holds between its config-reference markers.
std::string docs_block() {
  const std::string page = docs_page();
  const std::string begin = "<!-- config-reference: begin -->\n";
  const std::string end = "<!-- config-reference: end -->";
  const auto b = page.find(begin);
  const auto e = page.find(end);
  if (b == std::string::npos || e == std::string::npos || e < b) return "(no markers)";
  return page.substr(b + begin.size(), e - b - begin.size());
}

/// The section "What the keys mean" (up to the next second-level heading).
std::string explanations() {
  const std::string page = docs_page();
  const auto b = page.find("\n## What the keys mean\n");
  if (b == std::string::npos) return "";
  const auto e = page.find("\n## ", b + 1);
  return page.substr(b, e == std::string::npos ? std::string::npos : e - b);
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::stringstream in(s);
  std::string part;
  while (std::getline(in, part, sep)) parts.push_back(part);
  return parts;
}

/// Whether the backticked name `pattern` names `path`: component by component, `<any>` standing
/// for any one component (`<any>[]` for any list's entries).
bool names(const std::string& pattern, const std::string& path) {
  const auto want = split(pattern, '.');
  const auto have = split(path, '.');
  if (want.size() != have.size()) return false;
  for (std::size_t i = 0; i < want.size(); ++i) {
    const std::string& w = want[i];
    if (!w.empty() && w[0] == '<' && w.find('>') != std::string::npos) {
      const std::string suffix = w.substr(w.find('>') + 1);
      if (!have[i].ends_with(suffix) || have[i].size() <= suffix.size()) return false;
    } else if (w != have[i]) {
      return false;
    }
  }
  return true;
}

std::vector<std::string> backticked(const std::string& text) {
  std::vector<std::string> spans;
  for (auto b = text.find('`'); b != std::string::npos;) {
    const auto e = text.find('`', b + 1);
    if (e == std::string::npos) break;
    spans.push_back(text.substr(b + 1, e - b - 1));
    b = text.find('`', e + 1);
  }
  return spans;
}

/// The reference's keys (loading the rigs takes a while: once per test program).
const std::vector<ReferenceKey>& shipped_keys() {
  static const std::vector<ReferenceKey> keys = reference_keys(reference_rigs());
  return keys;
}

const ReferenceKey& row(const std::vector<ReferenceKey>& keys, const std::string& path) {
  const auto it =
      std::find_if(keys.begin(), keys.end(), [&](const ReferenceKey& k) { return k.path == path; });
  if (it == keys.end()) throw std::runtime_error("no row " + path);
  return *it;
}

// ---- (a) the page holds the generated tables ------------------------------------------------

TEST(ConfigReference, TheDocsHoldTheGeneratedTables) {
  EXPECT_EQ(docs_block(), config_reference_markdown())
      << "docs/configuration.md's configuration reference differs from what the readers read: "
         "paste the output of `build/daemon/shakectl config-reference` between the "
         "config-reference markers (and say what a new key means under \"What the keys mean\")";
}

// ---- (b) every key is explained ---------------------------------------------------------------

TEST(ConfigReference, EveryKeyIsExplainedUnderTheTables) {
  const std::string text = explanations();
  ASSERT_FALSE(text.empty()) << "docs/configuration.md has no section \"What the keys mean\"";
  const std::vector<std::string> spans = backticked(text);
  std::string missing;
  for (const ReferenceKey& k : shipped_keys()) {
    const bool named = std::any_of(spans.begin(), spans.end(),
                                   [&](const std::string& s) { return names(s, k.path); });
    if (!named) missing += "  " + k.path + "\n";
  }
  EXPECT_TRUE(missing.empty())
      << "docs/configuration.md, \"What the keys mean\", names no `path` of these keys (say "
         "what each means, by its full path):\n"
      << missing;
}

TEST(ConfigReference, AnglePlaceholdersStandForOneKey) {
  EXPECT_TRUE(names("servo.gains.<dof>.kp", "servo.gains.yaw.kp"));
  EXPECT_TRUE(names("backend.comedi.<channel>.scale", "backend.comedi.valve_outputs[].scale"));
  EXPECT_TRUE(names("tables[].actuators[].name", "tables[].actuators[].name"));
  EXPECT_FALSE(names("servo.gains.<dof>.kp", "servo.gains.kp"));
  EXPECT_FALSE(names("servo.gains.<dof>.kp", "servo.gain_max.x.kv"));
  EXPECT_FALSE(names("specimen.<list>[].damping_nspm", "specimen.flexible.damping_nspm"));
  EXPECT_FALSE(names("rig.name", "tables[].name"));
}

// ---- (c) what the recorder records --------------------------------------------------------------

struct Small {
  double given = 1.0;
  double absent = 2.5;
  int count = 4;
  bool flag = true;
  std::string label;
  std::array<double, 3> xyz{1, 2, 3};
  Dof dof = Dof::Y;
  std::vector<double> items;
};

std::vector<KeyRecord> record_small(const std::string& yaml, Small& s) {
  YamlContext ctx("small.yaml");
  KeySchema schema;
  ctx.record_keys(&schema);
  MapReader top(ctx, YAML::Load(yaml), "");
  with_section(top, "part", kReq, [&](MapReader& m) {
    m.number("given", s.given, in(0.0, 10.0), kOpt);
    m.number("absent", s.absent, positive(), kOpt);
    m.integer("count", s.count, 1, 9, kOpt);
    m.boolean("flag", s.flag, kOpt);
    m.string("label", s.label, kOpt);
    m.vec3("xyz", s.xyz, any_finite(), kOpt);
    m.when("`flag` is true").choice("dof", s.dof, {{"x", Dof::X}, {"y", Dof::Y}}, kOpt);
    for_each_item(m, "items", kOpt, [&](MapReader& item, int) {
      double v = 0;
      item.number("v", v, any_finite());
      s.items.push_back(v);
    });
  });
  top.finish();
  EXPECT_FALSE(ctx.failed()) << join(ctx.diagnostics());
  return schema.keys();
}

TEST(KeySchema, AnAbsentOptionalKeyRecordsItsVariablesValue) {
  Small s;
  const auto keys = record_small("part: {given: 3, items: [{v: 1}, {v: 2}]}", s);
  std::vector<std::string> paths;
  for (const auto& k : keys) paths.push_back(k.path);
  EXPECT_EQ(paths, (std::vector<std::string>{"part", "part.given", "part.absent", "part.count",
                                             "part.flag", "part.label", "part.xyz", "part.dof",
                                             "part.items", "part.items[].v", "part.items[].v"}));
  EXPECT_EQ(keys[1].default_value, "1") << "given: the value before the read, not 3";
  EXPECT_EQ(s.given, 3.0);
  EXPECT_EQ(keys[2].default_value, "2.5");
  EXPECT_EQ(keys[2].range, "> 0");
  EXPECT_EQ(keys[2].kind, KeyKind::Number);
  EXPECT_EQ(keys[3].default_value, "4");
  EXPECT_EQ(keys[3].range, "in [1, 9]");
  EXPECT_EQ(keys[4].default_value, "true");
  EXPECT_EQ(keys[5].default_value, "");
  EXPECT_EQ(keys[6].default_value, "[1, 2, 3]");
  EXPECT_EQ(keys[6].range, "finite");
  EXPECT_EQ(keys[7].kind, KeyKind::Choice);
  EXPECT_EQ(keys[7].default_value, "y");
  EXPECT_EQ(keys[7].choices, (std::vector<std::string>{"x", "y"}));
  EXPECT_EQ(keys[7].condition, "`flag` is true");
  EXPECT_EQ(keys[8].kind, KeyKind::Sections);
  EXPECT_EQ(keys[9].need, Need::Required);
  EXPECT_EQ(keys[9].default_value, "") << "a required key has no default";
  EXPECT_TRUE(keys[8].condition.empty()) << "when() applies to the next key only";
}

TEST(KeySchema, RecordingIsOffUnlessAsked) {
  YamlContext ctx("small.yaml");
  EXPECT_EQ(ctx.schema(), nullptr);
  MapReader top(ctx, YAML::Load("a: 1"), "");
  double a = 0;
  EXPECT_TRUE(top.when("never recorded").number("a", a, any_finite()));
  EXPECT_EQ(a, 1.0);
}

TEST(KeySchema, ListIndicesAreFolded) {
  EXPECT_EQ(fold_indices("tables[1].actuators[12].stroke_m"), "tables[].actuators[].stroke_m");
  EXPECT_EQ(fold_indices("a[].b"), "a[].b");
  EXPECT_EQ(fold_indices("a[x]"), "a[x]");
}

TEST(ConfigReference, AnOptionalKeyLeftOutShowsTheStructsDefault) {
  // sim.yaml sets the acceleration filter to 250 Hz and 3 substeps; left out, a rig gets
  // ServoConfig's and SimBackendConfig's defaults, and the table says those.
  const std::string sim = read_text(shipped_config_path("sim.yaml"));
  std::string text = replace_once(sim, "  acceleration_filter_hz: 250", "");
  text = replace_once(text, "    substeps: 3", "");
  const auto keys = reference_keys({{"small.yaml", text}});
  EXPECT_EQ(row(keys, "servo.acceleration_filter_hz").default_text,
            format_number(ServoConfig{}.acceleration_filter_hz));
  EXPECT_EQ(row(keys, "servo.acceleration_filter_hz").default_text, "40");
  EXPECT_EQ(row(keys, "backend.sim.substeps").default_text,
            std::to_string(SimBackendConfig{}.substeps));
  EXPECT_EQ(row(keys, "servo.acceleration_filter_hz").required, "no");
  EXPECT_EQ(row(keys, "servo.acceleration_filter_hz").range, "in [1, 1000]");
  EXPECT_EQ(row(keys, "rig.fs_hz").required, "yes");
  EXPECT_EQ(row(keys, "rig.fs_hz").default_text, "");
  // Given, the default is the same: what the variable held before the read.
  const auto given = reference_keys({{"sim.yaml", sim}});
  EXPECT_EQ(row(given, "servo.acceleration_filter_hz").default_text, "40");
  EXPECT_EQ(row(given, "daemon.socket_group").default_text, "none");
  EXPECT_EQ(row(given, "realtime.require").default_text, "`false`");
  EXPECT_EQ(row(given, "iteration.method").default_text, "`secant`");
  EXPECT_EQ(row(given, "iteration.method").range, "`adaptive`, `traditional`, `secant`");
}

TEST(ConfigReference, ADefaultDerivedFromTheRigSaysSoWithEachRigsValue) {
  const std::string sim = read_text(shipped_config_path("sim.yaml"));
  const std::string stronger =
      replace_once(sim, "supply_pressure_pa: 25.0e6", "supply_pressure_pa: 30.0e6");
  const auto keys = reference_keys({{"a.yaml", sim}, {"b.yaml", stronger}});
  // 0.9 (supply - return), docs/safety.md
  EXPECT_EQ(row(keys, "safety.actuator.pressure_pa.limit").default_text,
            "derived from the rig: 2.25e+07 in a.yaml; 2.7e+07 in b.yaml");
  // The same in both, and still derived: a rig with other numbers starts elsewhere.
  EXPECT_EQ(row(keys, "safety.dof.rotation_rad.limit").default_text,
            "derived from the rig: 0.03 in each shipped rig");
  EXPECT_EQ(row(keys, "safety.stroke.margin_m").default_text, "0.005") << "a constant";
}

TEST(ConfigReference, ANeedThatDependsOnOtherKeysSaysOnWhich) {
  const auto& keys = shipped_keys();
  EXPECT_EQ(row(keys, "backend.comedi").required, "if `kind` is `comedi`");
  EXPECT_EQ(row(keys, "backend.sim.faults[].mode").required, "if `kind` is `sensor_dropout`");
  EXPECT_EQ(row(keys, "specimen").required, "no");
  EXPECT_EQ(row(keys, "specimen.mass_kg").required, "yes");
  EXPECT_EQ(row(keys, "backend.comedi.digital.estop.active_low").default_text, "`true`");
  EXPECT_EQ(row(keys, "backend.comedi.digital.pump_enable.active_low").default_text, "`false`");
}

TEST(ConfigReference, EveryTopLevelSectionHasItsTable) {
  const std::string md = reference_markdown(shipped_keys());
  for (const char* section :
       {"rig", "hydraulics", "actuator", "tables", "specimen", "sensors", "backend", "servo",
        "limits", "realtime", "channels", "identification", "iteration", "daemon", "safety"}) {
    EXPECT_NE(md.find("### `" + std::string(section) + "`\n\n| key | type | range or choices |"),
              std::string::npos)
        << section;
  }
  // The keys only one backend or one rig reads are there too.
  EXPECT_NE(md.find("| `backend.comedi.valve_outputs[].null_v` |"), std::string::npos);
  EXPECT_NE(md.find("| `specimen.flexible.elements` |"), std::string::npos);
  EXPECT_NE(md.find("| `backend.sim.faults[].kind` |"), std::string::npos);
  EXPECT_NE(md.find("| `servo.gain_max.kp` |"), std::string::npos);
}

// ---- (d) recording changes nothing ------------------------------------------------------------

class ShippedRig : public ::testing::TestWithParam<const char*> {};

TEST_P(ShippedRig, LoadsTheSameWithAndWithoutTheRecorder) {
  const std::string text = read_text(shipped_config_path(GetParam()));
  const LoadResult plain = parse_rig_config(text, GetParam());
  KeySchema schema;
  const LoadResult recorded = parse_rig_config(text, GetParam(), &schema);
  ASSERT_TRUE(plain.ok()) << join(plain.errors);
  ASSERT_TRUE(recorded.ok()) << join(recorded.errors);
  EXPECT_FALSE(schema.keys().empty());
  EXPECT_TRUE(*plain.rig == *recorded.rig) << GetParam() << " loads differently when recorded";
}

TEST_P(ShippedRig, RefusesTheSameWithAndWithoutTheRecorder) {
  // Broken: an unknown key, a value out of range, a missing required key.
  std::string text = read_text(shipped_config_path(GetParam()));
  text = replace_once(text, "\nlimits:", "\nlimts: {}\nlimits:");
  text = replace_once(text, "  fs_hz: 1000", "  fs_hz: 5");
  const LoadResult plain = parse_rig_config(text, GetParam());
  KeySchema schema;
  const LoadResult recorded = parse_rig_config(text, GetParam(), &schema);
  EXPECT_FALSE(plain.ok());
  EXPECT_EQ(join(plain.errors), join(recorded.errors));
}

INSTANTIATE_TEST_SUITE_P(All, ShippedRig, ::testing::ValuesIn(kShipped));

TEST(ConfigReference, TheBuiltInRigsAreTheShippedFiles) {
  const auto& rigs = shipped_rig_texts();
  ASSERT_EQ(rigs.size(), std::size(kShipped));
  for (std::size_t i = 0; i < rigs.size(); ++i) {
    EXPECT_EQ(rigs[i].name, kShipped[i]);
    EXPECT_EQ(rigs[i].text, read_text(shipped_config_path(kShipped[i])))
        << kShipped[i] << " changed since CMake last ran: run the build again";
  }
}

}  // namespace
}  // namespace shake::config::config_reference_test
