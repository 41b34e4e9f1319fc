#include "daemon/web/console_hub.hpp"

#include <spdlog/spdlog.h>
#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

namespace shake::web {

namespace asio = boost::asio;
using nlohmann::json;
using namespace std::chrono_literals;

namespace {

constexpr auto kReconnect = 1000ms;
constexpr auto kScopeFlush = 100ms;
/// A summary.json bigger than this is not read for the list (the page links it anyway).
constexpr std::uintmax_t kMaxSummaryBytes = 8U << 20U;

/// The row of the campaign list: what summary.json says in brief.
json campaign_row(const std::filesystem::path& folder) {
  json row{{"name", folder.filename().string()}};
  const auto summary = folder / "summary.json";
  std::error_code ec;
  const auto size = std::filesystem::file_size(summary, ec);
  if (ec || size > kMaxSummaryBytes) return row;
  std::ifstream in(summary);
  const json s = json::parse(in, nullptr, false);
  if (!s.is_object()) {
    row["error"] = "summary.json is not JSON";
    return row;
  }
  for (const char* key : {"result", "method", "reason", "channels", "table_runs_to"}) {
    if (s.contains(key)) row[key] = s[key];
  }
  if (s.contains("reference") && s["reference"].is_object()) {
    row["reference"] = s["reference"].value("source", "");
  }
  if (s.contains("iterations") && s["iterations"].is_array() && !s["iterations"].empty()) {
    const json& last = s["iterations"].back();
    row["runs"] = s["iterations"].size();
    if (last.contains("rmse_rel") && last["rmse_rel"].is_array()) {
      double worst = 0;
      for (const auto& v : last["rmse_rel"]) {
        if (v.is_number()) worst = std::max(worst, v.get<double>());
      }
      row["worst_rmse_rel"] = worst;
    }
  }
  const auto written = std::filesystem::last_write_time(summary, ec);
  if (!ec) {
    row["written"] = std::chrono::duration_cast<std::chrono::seconds>(
                         written.time_since_epoch() -
                         (std::filesystem::file_time_type::clock::now().time_since_epoch() -
                          std::chrono::system_clock::now().time_since_epoch()))
                         .count();
  }
  row["report"] = std::filesystem::exists(folder / "report" / "index.html", ec);
  return row;
}

}  // namespace

ConsoleHub::ConsoleHub(asio::io_context& io, const WebOptions& options)
    : io_(io), options_(options), status_timer_(io), scope_timer_(io) {}

void ConsoleHub::schedule(std::chrono::milliseconds after, std::function<void()> f) {
  auto timer = std::make_shared<asio::steady_timer>(io_, after);
  timer->async_wait([timer, f = std::move(f)](const boost::system::error_code& ec) {
    if (!ec) f();
  });
}

void ConsoleHub::start() {
  connect_control();
  flush_scopes();
}

void ConsoleHub::connect_control() {
  if (connecting_) return;
  connecting_ = true;
  control_ = std::make_shared<DaemonLink>(io_, options_.socket, "status");
  control_->on_closed([this](const std::string& why) {
    spdlog::warn("daemon connection closed: {}", why);
    daemon_error_ = why;
    status_ = json::object();
    broadcast({{"type", "daemon"}, {"connected", false}, {"error", why}}, Delivery::Reliable);
    close_scope(channels_);
    close_scope(actuators_);
    if (events_) events_->close();
    schedule(kReconnect, [this] { connect_control(); });
  });
  control_->connect([this](const std::string& error) {
    connecting_ = false;
    if (!error.empty()) {
      if (daemon_error_ != error) spdlog::warn("daemon not reachable: {}", error);
      daemon_error_ = error;
      broadcast({{"type", "daemon"}, {"connected", false}, {"error", error}}, Delivery::Reliable);
      schedule(kReconnect, [this] { connect_control(); });
      return;
    }
    spdlog::info("connected to the daemon at {}", options_.socket);
    daemon_error_.clear();
    broadcast({{"type", "daemon"}, {"connected", true}}, Delivery::Reliable);
    connect_events();
    poll_status();
  });
}

void ConsoleHub::connect_events() {
  events_ = std::make_shared<DaemonLink>(io_, options_.socket, "events");
  events_->on_line([this](const json& line) {
    if (line.contains("event")) on_event(line);
  });
  events_->connect([this](const std::string& error) {
    if (!error.empty()) return;  // the control link's reconnect brings it back
    events_->send({{"cmd", "subscribe"}}, {});
  });
}

void ConsoleHub::poll_status() {
  if (!control_ || !control_->open()) return;
  if (!status_in_flight_) {
    status_in_flight_ = true;
    control_->send({{"cmd", "status"}}, [this](const json& reply) {
      status_in_flight_ = false;
      if (!reply.value("ok", false)) return;
      const bool first = status_.empty();
      status_ = reply;
      status_.erase("id");
      status_.erase("ok");
      if (first) refresh_campaigns();
      update_scopes();
      broadcast({{"type", "status"}, {"status", status_}}, Delivery::Latest);
    });
  }
  const auto period = std::chrono::milliseconds(
      static_cast<std::int64_t>(std::max(0.05, options_.status_period_s) * 1000));
  status_timer_.expires_after(period);
  status_timer_.async_wait([this](const boost::system::error_code& ec) {
    if (!ec) poll_status();
  });
}

void ConsoleHub::on_event(const json& e) {
  const std::string kind = e.value("event", "");
  if (kind == "iteration") {
    if (e.value("k", -1) == 0) iterations_ = json::array();
    if (iterations_.size() < kMaxIterations) iterations_.push_back(e);
  }
  recent_.push_back(e);
  while (recent_.size() > kRecentEvents) recent_.pop_front();
  broadcast({{"type", "event"}, {"event", e}}, Delivery::Reliable);
  if (kind == "job") refresh_campaigns();
}

void ConsoleHub::open_scope(ScopeLink& s, const std::string& name,
                            std::vector<std::string> signals) {
  const double fs = status_.value("fs_hz", 1000.0);
  const auto bucket = std::max<std::int64_t>(
      1, static_cast<std::int64_t>(std::llround(fs / std::max(1.0, options_.scope_rate_hz))));
  s.envelope = std::make_unique<ScopeEnvelope>(name, signals, bucket);
  s.link = std::make_shared<DaemonLink>(io_, options_.socket, "scope " + name);
  ScopeEnvelope* env = s.envelope.get();
  ScopeLink* slot = &s;
  s.link->on_line([env](const json& line) {
    const std::string kind = line.value("event", "");
    if (kind == "sample") {
      const auto& values = line["values"];
      std::vector<std::optional<double>> v(values.size());
      for (std::size_t i = 0; i < values.size(); ++i) {
        if (values[i].is_number()) v[i] = values[i].get<double>();
      }
      env->add(line.value("tick", std::uint64_t{0}), line.value("t_s", 0.0), v);
    } else if (kind == "gap") {
      env->add_lost(line.value("samples", std::uint64_t{0}));
    }
  });
  s.link->on_closed([slot](const std::string&) { slot->link.reset(); });
  auto link = s.link;
  link->connect([link, signals = std::move(signals), fs](const std::string& error) {
    if (!error.empty()) return;
    link->send({{"cmd", "monitor"}, {"signals", signals}, {"rate_hz", fs}, {"duration_s", 1e6}},
               [link](const json& reply) {
                 if (!reply.value("ok", false)) {
                   spdlog::warn("monitor refused: {}", reply.dump());
                   link->close();
                 }
               });
  });
}

void ConsoleHub::close_scope(ScopeLink& s) {
  if (s.link) {
    auto link = std::move(s.link);
    link->close();
  }
}

void ConsoleHub::update_scopes() {
  const bool running = daemon_connected();
  if (running && !channels_.link && status_.contains("channels")) {
    std::vector<std::string> signals;
    for (const auto& c : status_["channels"]) {
      signals.push_back(c.get<std::string>() + ".reference");
      signals.push_back(c.get<std::string>() + ".response");
    }
    signals.emplace_back("supply_pressure");
    open_scope(channels_, "channels", std::move(signals));
  }
  const bool wanted = std::any_of(clients_.begin(), clients_.end(),
                                  [](const ClientSink* c) { return c->wants_actuators(); });
  if (running && wanted && !actuators_.link && status_.contains("actuators")) {
    std::vector<std::string> signals;
    for (const char* what : {".displacement", ".pressure", ".valve"}) {
      for (const auto& a : status_["actuators"]) signals.push_back(a.get<std::string>() + what);
    }
    open_scope(actuators_, "actuators", std::move(signals));
  } else if (!wanted && actuators_.link) {
    close_scope(actuators_);
  }
}

void ConsoleHub::actuators_interest_changed() {
  update_scopes();
}

void ConsoleHub::flush_scopes() {
  for (ScopeLink* s : {&channels_, &actuators_}) {
    if (!s->envelope) continue;
    if (auto frame = s->envelope->take_frame()) broadcast(*frame, Delivery::Droppable);
  }
  scope_timer_.expires_after(kScopeFlush);
  scope_timer_.async_wait([this](const boost::system::error_code& ec) {
    if (!ec) flush_scopes();
  });
}

void ConsoleHub::broadcast(const json& message, Delivery how) {
  if (clients_.empty()) return;
  auto text = std::make_shared<const std::string>(message.dump());
  // A copy: a client may detach itself while being delivered to.
  const std::vector<ClientSink*> now(clients_.begin(), clients_.end());
  for (ClientSink* c : now) {
    if (clients_.count(c) != 0) c->deliver(text, how);
  }
}

void ConsoleHub::attach(ClientSink* c) {
  clients_.insert(c);
  update_scopes();
}

void ConsoleHub::detach(ClientSink* c) {
  clients_.erase(c);
  update_scopes();
}

json ConsoleHub::stats() const {
  json pages = json::array();
  for (const ClientSink* c : clients_) pages.push_back(c->stats());
  json scopes = json::object();
  for (const auto& [name, s] :
       {std::pair{"channels", &channels_}, std::pair{"actuators", &actuators_}}) {
    if (s->envelope) {
      scopes[name] = {{"open", s->link != nullptr},
                      {"lost_daemon", s->envelope->lost_daemon()},
                      {"dropped_console", s->envelope->dropped_buckets()}};
    }
  }
  return {{"pages", std::move(pages)},
          {"scopes", std::move(scopes)},
          {"daemon_connected", daemon_connected()}};
}

bool ConsoleHub::console_may_move() const {
  const auto client = status_.find("client");
  return client != status_.end() && client->is_object() && client->value("motion", false);
}

std::string ConsoleHub::data_dir() const {
  return status_.value("data_dir", std::string{});
}

void ConsoleHub::refresh_campaigns() {
  const std::string dir = data_dir();
  json rows = json::array();
  std::error_code ec;
  if (!dir.empty()) {
    for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
      std::error_code e2;
      if (!entry.is_directory(e2) || entry.is_symlink(e2)) continue;
      if (!std::filesystem::exists(entry.path() / "summary.json", e2)) continue;
      rows.push_back(campaign_row(entry.path()));
    }
  }
  std::sort(rows.begin(), rows.end(), [](const json& a, const json& b) {
    return a.value("written", std::int64_t{0}) > b.value("written", std::int64_t{0});
  });
  campaigns_ = std::move(rows);
  broadcast({{"type", "campaigns"}, {"campaigns", campaigns_}}, Delivery::Reliable);
}

json ConsoleHub::hello(const Session& s) const {
  json recent = json::array();
  for (const auto& e : recent_) recent.push_back(e);
  return {{"type", "hello"},
          {"role", role_name(s.role)},
          {"console_may_move", console_may_move()},
          {"motion", s.role == Role::Operator && console_may_move()},
          {"daemon", {{"connected", daemon_connected()}, {"error", daemon_error_}}},
          {"status", status_},
          {"recent", std::move(recent)},
          {"iterations", iterations_},
          {"campaigns", campaigns_}};
}

void ConsoleHub::command(json body, const std::string& who, std::function<void(const json&)> done) {
  const std::string cmd = body.value("cmd", "");
  spdlog::info("command '{}' from {}", cmd, who);
  if (!control_ || !control_->open()) {
    done(
        {{"ok", false},
         {"error", {{"code", "console_link_closed"}, {"message", "the daemon is not connected"}}}});
    return;
  }
  control_->send(std::move(body), [this, cmd, who, done = std::move(done)](const json& reply) {
    json r = reply;
    r.erase("id");
    spdlog::info("command '{}' from {}: {}", cmd, who,
                 r.value("ok", false) ? "ok" : r["error"].value("code", "error"));
    broadcast({{"type", "reply"}, {"cmd", cmd}, {"by", who}, {"reply", r}}, Delivery::Reliable);
    done(r);
  });
}

}  // namespace shake::web
