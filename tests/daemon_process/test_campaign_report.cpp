// `shakectl report DIR` on a real campaign folder (the bare tables in virtual time: identify,
// D0 and one adaptive iteration): every plot the issue lists comes out, non-empty and at its
// pixel size, inside one HTML page that needs no network; a folder with a missing or corrupt
// file gets a message that names it, and no report.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "config/diagnostic.hpp"
#include "control/io/signal_file.hpp"
#include "control/reference/reference_csv.hpp"
#include "control/reference/rpc3_loader.hpp"
#include "control/reference/rpc3_writer.hpp"
#include "daemon_process.hpp"

namespace shake::test::campaign_report_test {
namespace {

/// Width and height from a PNG's IHDR chunk, or {0, 0} when the file is no PNG.
std::pair<std::uint32_t, std::uint32_t> png_size(const fs::path& p) {
  const std::string b = read_file(p);
  if (b.size() < 24 || b.compare(1, 3, "PNG") != 0) return {0, 0};
  const auto be32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(b[at + i]);
    return v;
  };
  return {be32(16), be32(20)};
}

/// The campaign these tests read: identify, D0 and one adaptive iteration on the bare tables.
/// Returns what shakectl printed; `check` runs while the daemon is still up.
template <class Check>
std::string run_campaign(DaemonProcess& daemon, const fs::path& out, Check check) {
  daemon.make_reference();
  EXPECT_EQ(daemon.ctl("hydraulics on").exit_code, 0);
  const auto r = daemon.ctl(
      "campaign --reference ref.csv --identify --method adaptive "
      "--iterations 1 --out " +
      out.string());
  EXPECT_EQ(r.exit_code, 0) << r.output << daemon.log();
  check(daemon);
  return r.output;
}

/// Under CTest one campaign serves every test here: the test CampaignReportFolder.* makes it
/// in SHAKE_CAMPAIGN_REPORT_FOLDER (a CTest fixture the other tests require), and they read
/// copies of it. Run alone (no such variable), the suite makes its own.
fs::path shared_folder() {
  const char* dir = std::getenv("SHAKE_CAMPAIGN_REPORT_FOLDER");
  return dir != nullptr ? fs::path(dir) : fs::path();
}

TEST(CampaignReportFolder, ACampaignPrintsALinePerRunAndKeepsItsReferenceLoaded) {
  DaemonProcess daemon;
  const fs::path camp = daemon.dir() / "camp";
  const std::string out = run_campaign(daemon, camp, [](DaemonProcess& d) {
    // Before: "reference": null after a campaign, and `iterate` said no_reference.
    UnixClient c(d.socket());
    const json s = request(c, {{"cmd", "status"}});
    ASSERT_TRUE(s["reference"].is_object()) << s.dump();
    EXPECT_NE(s["reference"]["source"].get<std::string>().find("ref.csv"), std::string::npos)
        << s.dump();
  });
  // Before: nothing until the end, then "2 iteration(s)" for --iterations 1.
  EXPECT_NE(out.find("campaign completed: 1 iteration after D0 in "), std::string::npos) << out;
  for (const char* line : {"run: control 0\n", "run: learning 0\n", "run: control 1\n",
                           "iteration 0: 1 table runs, worst relative RMSE ",
                           "iteration 1: 3 table runs, worst relative RMSE "}) {
    EXPECT_NE(out.find(line), std::string::npos) << line << " in\n" << out;
  }
  EXPECT_LT(out.find("run: control 1"), out.find("campaign completed")) << "as it runs";
  EXPECT_EQ(out.find('\r'), std::string::npos) << "no bar without a terminal";
  const fs::path shared = shared_folder();
  if (!shared.empty() && !HasFailure()) {
    fs::remove_all(shared);
    fs::create_directories(shared.parent_path());
    fs::copy(camp, shared, fs::copy_options::recursive);
  }
}

class CampaignReport : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    work_ = new TempDir();
    const fs::path shared = shared_folder();
    if (!shared.empty()) {
      ASSERT_TRUE(fs::exists(shared / "summary.json"))
          << shared << ": made by CampaignReportFolder.*, the CTest fixture of these tests";
      fs::copy(shared, campaign(), fs::copy_options::recursive);
    } else {
      DaemonProcess daemon;
      run_campaign(daemon, campaign(), [](DaemonProcess&) {});
    }
  }
  static void TearDownTestSuite() {
    delete work_;
    work_ = nullptr;
  }
  static fs::path campaign() { return work_->path() / "camp"; }
  /// A copy of the campaign folder to break.
  static fs::path copy_of_campaign(const std::string& name) {
    const fs::path to = work_->path() / name;
    fs::remove_all(to);
    fs::copy(campaign(), to, fs::copy_options::recursive);
    fs::remove_all(to / "report");
    return to;
  }
  static ProcessResult report(const fs::path& dir) {
    return run_process(std::string(SHAKECTL) + " report " + dir.string());
  }
  static TempDir* work_;
};

TempDir* CampaignReport::work_ = nullptr;

TEST_F(CampaignReport, EveryPlotIsMadeAtItsSizeAndThePageHoldsThemAll) {
  const auto r = report(campaign());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const fs::path out = campaign() / "report";
  EXPECT_NE(r.output.find("report: " + (out / "index.html").string()), std::string::npos)
      << r.output;
  // Each plot at its pixel size (figure inches x 100 dpi): a plot that failed to draw, or drew
  // into another layout, shows here.
  std::map<std::string, std::pair<std::uint32_t, std::uint32_t>> expected = {
      {"rmse_iterations.png", {1200, 450}},   {"rmse_table_runs.png", {800, 450}},
      {"error_spectra.png", {1000, 600}},     {"frf.png", {1200, 900}},
      {"response_spectra.png", {1200, 1200}}, {"probe_line.png", {1200, 450}},
      {"model_error.png", {1200, 600}}};
  for (const char* c : {"X1", "Y1", "Z1", "X2", "Y2", "Z2"}) {
    expected[std::string("time_") + c + ".png"] = {1200, 600};
  }
  const std::string page = read_file(out / "index.html");
  for (const auto& [name, size] : expected) {
    ASSERT_TRUE(fs::exists(out / name)) << name;
    EXPECT_GT(fs::file_size(out / name), 10000u) << name << ": a plot has lines, axes and text";
    EXPECT_EQ(png_size(out / name), size) << name;
    EXPECT_NE(page.find("alt=\"" + name + "\" src=\"data:image/png;base64,"), std::string::npos)
        << name << " is not inline in the page";
  }
  EXPECT_EQ(page.find("http"), std::string::npos) << "the page needs no network";
  EXPECT_NE(page.find("Identification: coherence warnings"), std::string::npos);
  // Every figure says what it shows; the page says when, where, with what, and how fast.
  std::size_t captions = 0;
  for (auto at = page.find("<figcaption><b>"); at != std::string::npos;
       at = page.find("<figcaption><b>", at + 1)) {
    const auto end = page.find("</figcaption>", at);
    EXPECT_GT(end - at, 80u) << page.substr(at, end - at) << ": a caption is a sentence";
    ++captions;
  }
  EXPECT_EQ(captions, expected.size());
  const json s0 = json::parse(read_file(campaign() / "summary.json"));
  const json& prov = s0["provenance"];
  for (const std::string& v :
       {prov["started_utc"].get<std::string>(), prov["rig"].get<std::string>(),
        prov["software"]["version"].get<std::string>(),
        prov["software"]["git_revision"].get<std::string>()}) {
    EXPECT_NE(page.find(v), std::string::npos) << v << " is not on the page";
  }
  EXPECT_NE(page.find("Table runs to reach a worst channel of 10 / 5 / 3 %: 10%: "),
            std::string::npos);
  for (const char* row :
       {"broadband relative RMSE, %", "peak against the reference&#x27;s, %",
        "PSA (5 %) periods outside +-10 %, %", "noise floor (noise / reference RMS), %"}) {
    EXPECT_NE(page.find(row), std::string::npos) << row;
  }
  // The data the plots are drawn from is screen-sized: min/max envelopes of 1500 buckets a
  // trace, whatever the record's length (a 150 s record at 1 kHz once made 30 MB).
  const json data = json::parse(read_file(out / "report_data.json"));
  for (const auto& ch : data["channels"]) {
    EXPECT_LE(ch["trace"]["whole"]["achieved"]["max"].size(), 1500u);
    EXPECT_LE(ch["trace"]["strong"]["reference"]["min"].size(), 1500u);
    const auto window = ch["trace"]["arias_5_95_s"];
    EXPECT_LT(window[0].get<double>(), window[1].get<double>());
  }
  EXPECT_LT(fs::file_size(out / "report_data.json"), 3'000'000u);
  // The probe line the plots need is in summary.json: alpha_k and diag J_k per entry.
  const json s = json::parse(read_file(campaign() / "summary.json"));
  EXPECT_NEAR(s["probe_hz"].get<double>(), 14.947,
              0.5 / s["reference"]["duration_s"].get<double>());
  for (const auto& e : s["iterations"]) {
    ASSERT_TRUE(e.contains("probe")) << e.dump();
    EXPECT_EQ(e["probe"]["alpha"].size(), 2u);
    EXPECT_EQ(e["probe"]["impedance_diag"].size(), 6u);
  }
  EXPECT_NE(s["iterations"][1]["probe"]["alpha"], json({0.0, 0.0})) << "the step's alpha_1";
}

/// What headless Chromium (Debian's) made of a page: the body's data-figures ("12 of 12",
/// the page's own count of decoded figures) and every console line (a console message or an
/// uncaught error: Chromium logs both as CONSOLE).
struct BrowserLoad {
  int exit_code = -1;
  std::string figures;
  std::vector<std::string> console;
  std::string log;
};

BrowserLoad load_in_chromium(const fs::path& page, const fs::path& work) {
  BrowserLoad out;
  fs::create_directories(work);
  const fs::path dom = work / "dom.html", log = work / "chromium.log";
  // No sandbox: the tests may run as root, where Chromium refuses its sandbox. The file is
  // all the page needs; the profile stays in the test's folder.
  // In parentheses: run_process adds its own 2>&1, which must not take the log's place.
  const std::string command =
      "(timeout 120 chromium --headless --no-sandbox --disable-gpu --no-first-run "
      "--disable-background-networking --disable-extensions --enable-logging=stderr --v=0 "
      "--user-data-dir=" +
      (work / "profile").string() + " --virtual-time-budget=10000 --dump-dom file://" +
      page.string() + " > " + dom.string() + " 2> " + log.string() + ")";
  out.exit_code = run_process(command).exit_code;
  const std::string text = read_file(dom);
  const std::string key = "data-figures=\"";
  if (const auto at = text.find(key); at != std::string::npos) {
    out.figures = text.substr(at + key.size(), text.find('"', at + key.size()) - at - key.size());
  }
  out.log = read_file(log);
  std::istringstream lines(out.log);
  for (std::string line; std::getline(lines, line);) {
    if (line.find(":CONSOLE") != std::string::npos) out.console.push_back(line);
  }
  return out;
}

TEST_F(CampaignReport, HeadlessChromiumLoadsEveryFigureWithNoConsoleError) {
  if (!fs::exists("/usr/bin/chromium")) {
    FAIL() << "chromium is not installed (.ci/install-deps.sh installs it): the test of the "
              "report in a real browser cannot run";
  }
  const fs::path dir = copy_of_campaign("browser");
  ASSERT_EQ(report(dir).exit_code, 0);
  const fs::path page = dir / "report" / "index.html";
  const BrowserLoad good = load_in_chromium(page, dir / "good");
  ASSERT_EQ(good.exit_code, 0) << good.log;
  EXPECT_EQ(good.figures, "13 of 13") << good.log;
  EXPECT_TRUE(good.console.empty()) << good.console.front();

  // The same checks catch a figure that does not decode and a script error.
  std::string broken = read_file(page);
  const auto image = broken.find("base64,") + 7;
  broken.replace(image, 64, std::string(64, '!'));
  const auto end = broken.rfind("</body>");
  broken.insert(end, "<script>undefined_function();</script>");
  std::ofstream(dir / "report" / "broken.html") << broken;
  const BrowserLoad bad = load_in_chromium(dir / "report" / "broken.html", dir / "bad");
  EXPECT_EQ(bad.figures, "12 of 13") << bad.log;
  ASSERT_EQ(bad.console.size(), 1u) << bad.log;
  EXPECT_NE(bad.console[0].find("undefined_function is not defined"), std::string::npos)
      << bad.console[0];
}

/// The median of `values` at the lines of `f_hz` in [lo, hi].
double median_in(const json& f_hz, const json& values, double lo, double hi) {
  std::vector<double> v;
  for (std::size_t i = 0; i < f_hz.size(); ++i) {
    const double f = f_hz[i].get<double>();
    if (f >= lo && f <= hi) v.push_back(values[i].get<double>());
  }
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

TEST_F(CampaignReport, TheModelErrorIsOneForTheFrfTheRigGaveAndShowsAPhaseFlip) {
  // The campaign's FRF was identified on this rig: g = 1 over the band, Eq. 13's radius
  // |1 - 0.5 g| = 0.5.
  const fs::path dir = copy_of_campaign("model_error");
  ASSERT_EQ(report(dir).exit_code, 0);
  const json m = json::parse(read_file(dir / "report" / "report_data.json"))["model_error"];
  EXPECT_NEAR(median_in(m["f_hz"], m["gain"], 2.0, 18.0), 1.0, 0.05) << m.dump();
  EXPECT_NEAR(median_in(m["f_hz"], m["radius"], 2.0, 18.0), 0.5, 0.05);
  EXPECT_NEAR(median_in(m["f_hz"], m["phase_deg"], 2.0, 18.0), 0.0, 5.0);
  // The same run against an FRF turned by 180 degrees on 5-15 Hz: there the model is wrong by
  // -1 (|arg g| = 180), the radius 1.5, and a fixed gain diverges.
  const fs::path frf = dir / "frf.csv";
  ASSERT_EQ(run_process(std::string(SHAKECTL) + " frf perturb " + frf.string() + " " +
                        frf.string() + " --phase-deg 180 --band 5:15")
                .exit_code,
            0);
  fs::remove_all(dir / "report");
  ASSERT_EQ(report(dir).exit_code, 0);
  const json w = json::parse(read_file(dir / "report" / "report_data.json"))["model_error"];
  std::vector<double> flipped;
  for (const auto& p : w["phase_deg"]) flipped.push_back(std::abs(p.get<double>()));
  json abs_phase = flipped;
  EXPECT_NEAR(median_in(w["f_hz"], abs_phase, 6.0, 14.0), 180.0, 5.0) << w.dump();
  EXPECT_NEAR(median_in(w["f_hz"], w["radius"], 6.0, 14.0), 1.5, 0.05);
  EXPECT_NEAR(median_in(w["f_hz"], w["radius"], 16.0, 18.0), 0.5, 0.05) << "outside it, as before";
}

// Each channel's plots are labelled in its unit from summary.json's channel_units (rad/s^2 for
// a rotation); a folder from before that field is in g. The figures are drawn with the units
// mixed (the first channel relabelled as a rotation would be).
TEST_F(CampaignReport, EachChannelIsInItsUnitAndAnOlderFolderInG) {
  const fs::path dir = copy_of_campaign("units");
  nlohmann::json summary = nlohmann::json::parse(read_file(dir / "summary.json"));
  ASSERT_EQ(summary["channel_units"].size(), summary["channels"].size());
  summary["channel_units"][0] = "rad/s^2";
  std::ofstream(dir / "summary.json") << summary.dump();
  auto r = report(dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  nlohmann::json data = nlohmann::json::parse(read_file(dir / "report" / "report_data.json"));
  EXPECT_EQ(data["channels"][0]["unit"], "rad/s^2");
  EXPECT_EQ(data["channels"][1]["unit"], "g");
  EXPECT_TRUE(fs::exists(dir / "report" / "error_spectra.png"));

  summary.erase("channel_units");
  std::ofstream(dir / "summary.json") << summary.dump();
  fs::remove_all(dir / "report");
  r = report(dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  data = nlohmann::json::parse(read_file(dir / "report" / "report_data.json"));
  for (const auto& ch : data["channels"]) EXPECT_EQ(ch["unit"], "g");
}

TEST_F(CampaignReport, AMissingRunFileIsNamedAndNoReportIsMade) {
  const fs::path dir = copy_of_campaign("missing-run");
  fs::remove(dir / "iter_1.h5");
  const auto r = report(dir);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find((dir / "iter_1.h5").string() + ": missing"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "report"));
}

TEST_F(CampaignReport, ACorruptSummaryOrFrfIsNamed) {
  const fs::path dir = copy_of_campaign("corrupt");
  std::string summary = read_file(dir / "summary.json");
  std::ofstream(dir / "summary.json") << summary.substr(0, summary.size() / 2);
  auto r = report(dir);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find((dir / "summary.json").string() + ": not valid JSON"), std::string::npos)
      << r.output;

  std::ofstream(dir / "summary.json") << summary;
  const std::string frf = read_file(dir / "frf.csv");
  std::ofstream(dir / "frf.csv") << frf.substr(0, frf.size() / 3) << "\nnot,a,number\n";
  r = report(dir);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find((dir / "frf.csv").string() + ":"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "report"));
}

TEST_F(CampaignReport, ATruncatedRunFileIsNamed) {
  const fs::path dir = copy_of_campaign("truncated-run");
  fs::resize_file(dir / "iter_1.h5", fs::file_size(dir / "iter_1.h5") / 2);
  const auto r = report(dir);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find((dir / "iter_1.h5").string() + ":"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "report"));
}

// `results export`: the CSVs of earlier versions from the run files, the same samples (32-bit
// ones to their precision), and a damaged run file named before anything is written.
TEST_F(CampaignReport, ResultsExportWritesTheRunsAsCsv) {
  const fs::path dir = copy_of_campaign("export");
  const auto r = run_process(std::string(SHAKECTL) + " results export " + dir.string() + " --out " +
                             (dir / "csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f :
       {"reference.csv", "noise_response.csv", "identify_drive.csv", "identify_response.csv",
        "iter_0_drive.csv", "iter_0_response.csv", "learn_0_drive.csv", "learn_0_response.csv",
        "iter_1_drive.csv", "iter_1_response.csv"}) {
    EXPECT_TRUE(fs::exists(dir / "csv" / f)) << f << "\n" << r.output;
  }
  // The unit is in the file (a drive's m, a response's g); a response reads back as a
  // reference, a drive (m) is no acceleration and is refused as one.
  EXPECT_EQ(read_file(dir / "csv" / "iter_1_drive.csv").rfind("# unit: m\nt_s,X1,", 0), 0u);
  EXPECT_EQ(read_file(dir / "csv" / "iter_1_response.csv").rfind("# unit: g\nt_s,X1,", 0), 0u);
  EXPECT_THROW(control::load_reference_csv((dir / "csv" / "iter_1_drive.csv").string()),
               config::InputError);
  for (const char* kind : {"drive", "response"}) {
    const control::Signals h5 = control::read_signal_file((dir / "iter_1.h5").string(), kind);
    std::string text = read_file(dir / "csv" / (std::string("iter_1_") + kind + ".csv"));
    text = text.substr(text.find('\n') + 1);  // the unit line: m is no acceleration
    const control::RecordSet csv = control::parse_reference_csv(text, kind);
    ASSERT_EQ(csv.size(), h5.channels.size());
    for (std::size_t c = 0; c < csv.size(); ++c) {
      EXPECT_EQ(csv[c].channel, h5.channels[c]);
      EXPECT_DOUBLE_EQ(csv[c].dt_s, 0.001);
      ASSERT_EQ(csv[c].g.size(), h5.samples.rows());
      // The drive is exact; a 32-bit response prints the shortest digits of its float, which
      // read back as a float is that float.
      const Eigen::VectorXd stored = h5.samples.col(static_cast<Eigen::Index>(c));
      if (h5.format == control::SampleFormat::Float64) {
        EXPECT_TRUE(csv[c].g == stored) << kind << " " << csv[c].channel;
      } else {
        EXPECT_TRUE(csv[c].g.cast<float>() == stored.cast<float>()) << kind << " " << c;
      }
    }
  }
  // --format rpc3: the last control run's drive as an MTS RPC III file, read back by the
  // project's reader as the 32-bit floats it holds, the last frame held at the last value.
  const auto rpc3 =
      run_process(std::string(SHAKECTL) + " results export " + dir.string() + " --format rpc3");
  ASSERT_EQ(rpc3.exit_code, 0) << rpc3.output;
  const control::Signals drive = control::read_signal_file((dir / "iter_1.h5").string(), "drive");
  const control::Rpc3File file =
      control::load_rpc3_file((dir / "rpc3" / "iter_1_drive.drv").string());
  ASSERT_EQ(file.channels.size(), drive.channels.size());
  EXPECT_DOUBLE_EQ(file.dt_s, 0.001);
  const auto n = drive.samples.rows();
  for (std::size_t c = 0; c < file.channels.size(); ++c) {
    const auto& ch = file.channels[c];
    EXPECT_EQ(ch.desc, drive.channels[c]);
    EXPECT_EQ(ch.units, "m");
    ASSERT_EQ(static_cast<std::size_t>(ch.values.size()),
              control::rpc3_padded_samples(static_cast<std::size_t>(n)));
    const Eigen::VectorXd stored = drive.samples.col(static_cast<Eigen::Index>(c));
    EXPECT_TRUE(ch.values.head(n).cast<float>() == stored.cast<float>()) << ch.desc;
    EXPECT_TRUE((ch.values.tail(ch.values.size() - n).array() ==
                 static_cast<double>(static_cast<float>(stored[n - 1])))
                    .all())
        << "the padding holds the last value";
  }
  bool drive_type = false;
  for (const auto& [key, value] : file.header) drive_type |= key == "TIME_TYPE" && value == "DRIVE";
  EXPECT_TRUE(drive_type);

  const fs::path broken = copy_of_campaign("export-broken");
  std::ofstream(broken / "learn_0.h5") << "t_s,X1\n";
  const auto refused = run_process(std::string(SHAKECTL) + " results export " + broken.string());
  EXPECT_NE(refused.exit_code, 0);
  EXPECT_NE(refused.output.find((broken / "learn_0.h5").string() + ": not an HDF5 file"),
            std::string::npos)
      << refused.output;
  EXPECT_FALSE(fs::exists(broken / "csv")) << "nothing written";
}

}  // namespace
}  // namespace shake::test::campaign_report_test
