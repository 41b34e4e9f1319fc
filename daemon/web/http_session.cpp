// One browser connection: reads requests (bounded), checks Host, session and CSRF, routes them,
// logs each with who sent it, and hands /ws over to a WebSocket session.
#include <spdlog/spdlog.h>
#include <sys/stat.h>

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "daemon/web/report_runner.hpp"
#include "daemon/web/request_rules.hpp"
#include "daemon/web/web_assets.hpp"
#include "daemon/web/web_server.hpp"
#include "daemon/web/ws_session.hpp"

namespace shake::web {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using nlohmann::json;
using Request = http::request<http::string_body>;
using Response = http::response<http::string_body>;

namespace {

constexpr const char* kCookie = "shaketable_session";
/// The page's own policy: its script and style files only, its WebSocket, nothing else.
constexpr const char* kPagePolicy =
    "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' data:; "
    "connect-src 'self'; frame-ancestors 'none'; base-uri 'none'; form-action 'self'";
/// A campaign report: its one inline script and inline figures, sandboxed (an opaque origin:
/// it cannot reach the console's API with the operator's cookie).
constexpr const char* kReportPolicy =
    "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data:; "
    "frame-ancestors 'none'; sandbox allow-scripts";
/// How long a command's HTTP reply waits for the daemon's before saying "pending" (the reply
/// reaches the page on its live feed either way).
constexpr auto kReplyWait = std::chrono::seconds(2);

std::string cookie_header(const Session& s) {
  // HttpOnly: no script reads it; SameSite=Strict: no other site's page sends it. Not Secure:
  // the console serves plain HTTP on loopback (a tunnel carries it; docs/operator-guide.md).
  return std::string(kCookie) + "=" + s.id + "; Path=/; HttpOnly; SameSite=Strict";
}

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(ServerContext& ctx, asio::ip::tcp::socket socket)
      : ctx_(ctx), stream_(std::move(socket)) {
    beast::error_code ec;
    const auto ep = stream_.socket().remote_endpoint(ec);
    peer_ = ec ? "?" : ep.address().to_string() + ":" + std::to_string(ep.port());
  }

  void read() {
    parser_.emplace();
    parser_->header_limit(kMaxHeaderBytes);
    parser_->body_limit(kMaxBodyBytes);
    stream_.expires_after(std::chrono::seconds(30));
    auto self = shared_from_this();
    http::async_read(stream_, buffer_, *parser_, [self](beast::error_code ec, std::size_t) {
      if (ec == http::error::end_of_stream || ec == beast::error::timeout) {
        self->shut();
        return;
      }
      if (ec) {
        if (ec == http::error::body_limit || ec == http::error::header_limit) {
          Response res{http::status::payload_too_large, 11};
          self->finish(std::move(res), "request over the limit", nullptr, false);
          return;
        }
        self->shut();
        return;
      }
      self->handle(self->parser_->release());
    });
  }

 private:
  void shut() {
    beast::error_code ignored;
    stream_.socket().shutdown(asio::ip::tcp::socket::shutdown_send, ignored);
  }

  static Response text(http::status status, const std::string& body,
                       const char* type = "text/plain; charset=utf-8") {
    Response res{status, 11};
    res.set(http::field::content_type, type);
    res.body() = body;
    return res;
  }
  static Response json_response(http::status status, const json& body) {
    return text(status, body.dump(), "application/json");
  }

  /// Sends `res` with the headers every response has, logs the request, and reads the next.
  void finish(Response res, const std::string& note, const Session* s, bool keep = true) {
    res.set(http::field::server, "shaketable-web");
    res.set(http::field::cache_control, "no-store");
    res.set("X-Content-Type-Options", "nosniff");
    res.set("X-Frame-Options", "DENY");
    res.set("Referrer-Policy", "no-referrer");
    if (res.find("Content-Security-Policy") == res.end()) {
      res.set("Content-Security-Policy", kPagePolicy);
    }
    res.keep_alive(keep && keep_alive_);
    res.prepare_payload();
    spdlog::info("{} {} {} {}{}{}", peer_, method_, redact(target_), res.result_int(),
                 s != nullptr ? std::string(" ") + role_name(s->role) + " " + s->short_id() : "",
                 note.empty() ? "" : ": " + note);
    auto holder = std::make_shared<Response>(std::move(res));
    auto self = shared_from_this();
    http::async_write(stream_, *holder, [self, holder](beast::error_code ec, std::size_t) {
      if (ec || !holder->keep_alive()) {
        self->shut();
        return;
      }
      self->read();
    });
  }

  void handle(Request req) {
    method_ = std::string(req.method_string());
    target_ = std::string(req.target());
    keep_alive_ = req.keep_alive();
    const std::string host(req[http::field::host]);
    if (!host_allowed(host, ctx_.bound)) {
      finish(text(http::status::misdirected_request, "this console is not " + host + "\n"),
             "Host refused", nullptr, false);
      return;
    }
    const std::string path(target_path(target_));
    Session* session = nullptr;
    if (const auto c = cookie_value(req[http::field::cookie], kCookie)) {
      session = ctx_.sessions.find(*c);
    }
    const auto origin = req.find(http::field::origin) == req.end()
                            ? std::optional<std::string_view>{}
                            : std::optional<std::string_view>{req[http::field::origin]};

    if (path == "/ws") {
      if (!beast::websocket::is_upgrade(req)) {
        finish(text(http::status::bad_request, "a WebSocket upgrade only\n"), "", session);
        return;
      }
      if (!origin_allowed(origin, host, true)) {
        finish(text(http::status::forbidden, "this page's origin may not open the live feed\n"),
               "WebSocket from a foreign Origin " + std::string(origin.value_or("(none)")), session,
               false);
        return;
      }
      if (session == nullptr) {
        finish(text(http::status::unauthorized, "load the console's page first\n"),
               "WebSocket without a session", nullptr, false);
        return;
      }
      spdlog::info("{} GET /ws 101 {} {}", peer_, role_name(session->role), session->short_id());
      start_ws_session(ctx_, std::move(stream_), std::move(req), *session, peer_);
      return;
    }

    if (req.method() == http::verb::get || req.method() == http::verb::head) {
      get(req, path, session);
      return;
    }
    if (req.method() != http::verb::post) {
      // No CORS: a preflight (OPTIONS) or anything else gets no Access-Control-* header.
      Response res = text(http::status::method_not_allowed, "GET or POST\n");
      res.set(http::field::allow, "GET, HEAD, POST");
      finish(std::move(res), "", session);
      return;
    }
    post(req, path, session, origin, host);
  }

  void get(const Request& req, const std::string& path, Session* session) {
    if (path == "/" || path == "/index.html") {
      Response res;
      if (const auto token = query_value(req.target(), "token")) {
        Session* logged_in = ctx_.sessions.login_with_token(*token);
        if (logged_in == nullptr) {
          finish(
              text(http::status::forbidden, "wrong token: use the address the console printed\n"),
              "wrong token", session);
          return;
        }
        // A fresh session (never the one the browser came with), then the address without
        // the token, so that it stays out of the history and of any Referer.
        Session& fresh = *logged_in;
        res = text(http::status::see_other, "");
        res.set(http::field::location, "/");
        res.set(http::field::set_cookie, cookie_header(fresh));
        finish(std::move(res), "logged in with the token", &fresh);
        return;
      }
      const auto page = find_asset("/");
      res = text(http::status::ok, std::string(page->body), page->content_type.data());
      if (session == nullptr) {
        session = &ctx_.sessions.create();
        res.set(http::field::set_cookie, cookie_header(*session));
      }
      finish(std::move(res), "", session);
      return;
    }
    if (const auto asset = find_asset(path)) {
      finish(text(http::status::ok, std::string(asset->body), asset->content_type.data()), "",
             session);
      return;
    }
    if (path == "/api/session") {
      if (session == nullptr) {
        finish(json_response(http::status::unauthorized, {{"error", "no session: load / first"}}),
               "", nullptr);
        return;
      }
      const auto& client = ctx_.hub.status().value("client", json::object());
      finish(json_response(http::status::ok, {{"role", role_name(session->role)},
                                              {"csrf", session->csrf},
                                              {"console_user", client.value("user", "")},
                                              {"console_may_move", ctx_.hub.console_may_move()},
                                              {"motion", session->role == Role::Operator &&
                                                             ctx_.hub.console_may_move()},
                                              {"password_login", !ctx_.password_hash.empty()}}),
             "", session);
      return;
    }
    if (session == nullptr) {
      finish(text(http::status::unauthorized, "load the console's page first\n"), "", nullptr);
      return;
    }
    if (path == "/api/status") {
      finish(json_response(http::status::ok, ctx_.hub.status()), "", session);
      return;
    }
    if (path == "/api/stats") {
      finish(json_response(http::status::ok, ctx_.hub.stats()), "", session);
      return;
    }
    if (path == "/api/campaigns") {
      ctx_.hub.refresh_campaigns();
      finish(json_response(http::status::ok, ctx_.hub.campaigns()), "", session);
      return;
    }
    constexpr std::string_view kReports = "/report/";
    if (path.rfind(kReports, 0) == 0) {
      report(path.substr(kReports.size()), session);
      return;
    }
    finish(text(http::status::not_found, "not found\n"), "", session);
  }

  void report(const std::string& name, Session* session) {
    const std::string dir = ctx_.hub.data_dir();
    if (!campaign_name_ok(name) || dir.empty()) {
      finish(text(http::status::not_found, "no such campaign\n"), "", session);
      return;
    }
    const std::filesystem::path folder = std::filesystem::path(dir) / name;
    struct stat st {};
    if (lstat(folder.c_str(), &st) != 0 || !S_ISDIR(st.st_mode) ||
        !std::filesystem::exists(folder / "summary.json")) {
      finish(text(http::status::not_found, "no campaign " + name + " in " + dir + "\n"), "",
             session);
      return;
    }
    const auto page = folder / "report" / "index.html";
    std::error_code ec;
    const bool stale = !std::filesystem::exists(page, ec) ||
                       std::filesystem::last_write_time(page, ec) <
                           std::filesystem::last_write_time(folder / "summary.json", ec);
    const std::string id = session->id;
    if (!stale) {
      serve_report(page, id);
      return;
    }
    auto self = shared_from_this();
    make_report(ctx_.io, ctx_.options.shakectl, folder.string(),
                [self, page, id](const std::string& error) {
                  if (!error.empty()) {
                    self->finish(text(http::status::internal_server_error, error + "\n"),
                                 "report failed", self->ctx_.sessions.find(id));
                    return;
                  }
                  self->ctx_.hub.refresh_campaigns();
                  self->serve_report(page, id);
                });
  }

  void serve_report(const std::filesystem::path& page, const std::string& session_id) {
    Session* s = ctx_.sessions.find(session_id);
    // O_NOFOLLOW: a report page replaced by a symlink is not followed out of the folder.
    const int fd = ::open(page.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0) {
      finish(text(http::status::not_found, "no report page\n"), "", s);
      return;
    }
    std::string body;
    std::array<char, 65536> buf{};
    ssize_t n = 0;
    while ((n = ::read(fd, buf.data(), buf.size())) > 0)
      body.append(buf.data(), static_cast<std::size_t>(n));
    ::close(fd);
    Response res = text(http::status::ok, body, "text/html; charset=utf-8");
    res.set("Content-Security-Policy", kReportPolicy);
    finish(std::move(res), "", s);
  }

  void post(const Request& req, const std::string& path, Session* session,
            std::optional<std::string_view> origin, const std::string& host) {
    // CSRF: the session's token in a header (a form or another site's page cannot set it), a
    // JSON body (no simple request carries one), and, when the browser says, our own Origin.
    const auto refuse = [&](http::status st, const std::string& why) {
      finish(json_response(st, {{"error", why}}), why, session);
    };
    if (session == nullptr) return refuse(http::status::unauthorized, "no session: load / first");
    if (!origin_allowed(origin, host, false)) {
      return refuse(http::status::forbidden, "a request from a foreign Origin");
    }
    if (!constant_time_equal(std::string(req["X-CSRF-Token"]), session->csrf)) {
      return refuse(http::status::forbidden, "missing or wrong X-CSRF-Token");
    }
    if (req[http::field::content_type].substr(0, 16) != "application/json") {
      return refuse(http::status::unsupported_media_type, "the body must be application/json");
    }
    const json body = json::parse(req.body(), nullptr, false);
    if (path == "/api/login") {
      login(body, session);
      return;
    }
    if (path != "/api/command") return refuse(http::status::not_found, "not found");
    if (const auto refusal = check_command(body, session->role, ctx_.hub.console_may_move())) {
      return refuse(static_cast<http::status>(refusal->status), refusal->message);
    }
    const std::string who = peer_ + " " + role_name(session->role) + " " + session->short_id();
    auto self = shared_from_this();
    auto answered = std::make_shared<bool>(false);
    auto timer = std::make_shared<asio::steady_timer>(ctx_.io, kReplyWait);
    const std::string id = session->id;
    const std::string cmd = body.value("cmd", "");
    ctx_.hub.command(body, who, [self, answered, timer, id, cmd](const json& reply) {
      timer->cancel();
      if (*answered) return;
      *answered = true;
      self->finish(json_response(http::status::ok, reply), "'" + cmd + "' answered",
                   self->ctx_.sessions.find(id));
    });
    timer->async_wait([self, answered, id, cmd](const beast::error_code& ec) {
      if (ec || *answered) return;
      *answered = true;
      self->finish(json_response(http::status::accepted, {{"pending", true}, {"cmd", cmd}}),
                   "'" + cmd + "' sent, its reply comes on the live feed",
                   self->ctx_.sessions.find(id));
    });
  }

  void login(const json& body, Session* session) {
    const std::string password =
        body.is_object() && body.contains("password") && body["password"].is_string()
            ? body["password"].get<std::string>()
            : "";
    if (ctx_.password_hash.empty() || !password_matches(password, ctx_.password_hash)) {
      // A wrong password costs a second (the page waits; guessing is slow).
      auto self = shared_from_this();
      auto timer = std::make_shared<asio::steady_timer>(ctx_.io, std::chrono::seconds(1));
      const std::string id = session->id;
      const bool configured = !ctx_.password_hash.empty();
      timer->async_wait([self, timer, id, configured](const beast::error_code&) {
        self->finish(json_response(http::status::forbidden,
                                   {{"error", configured ? "wrong password"
                                                         : "no password is configured: use the "
                                                           "token the console printed"}}),
                     "password refused", self->ctx_.sessions.find(id));
      });
      return;
    }
    Session& fresh = ctx_.sessions.create_operator();
    Response res = json_response(http::status::ok, {{"role", "operator"}, {"csrf", fresh.csrf}});
    res.set(http::field::set_cookie, cookie_header(fresh));
    finish(std::move(res), "logged in with the password", &fresh);
  }

  ServerContext& ctx_;
  beast::tcp_stream stream_;
  beast::flat_buffer buffer_{kMaxHeaderBytes + kMaxBodyBytes};
  std::optional<http::request_parser<http::string_body>> parser_;
  std::string peer_;
  std::string method_;
  std::string target_;
  bool keep_alive_ = true;
};

}  // namespace

void start_http_session(ServerContext& ctx, asio::ip::tcp::socket socket) {
  std::make_shared<HttpSession>(ctx, std::move(socket))->read();
}

WebServer::WebServer(ServerContext& ctx) : ctx_(ctx), acceptor_(ctx.io) {}

std::uint16_t WebServer::listen() {
  const auto address = asio::ip::make_address(
      ctx_.options.listen.host == "localhost" ? "127.0.0.1" : ctx_.options.listen.host);
  const asio::ip::tcp::endpoint ep(address, ctx_.options.listen.port);
  acceptor_.open(ep.protocol());
  acceptor_.set_option(asio::socket_base::reuse_address(true));
  acceptor_.bind(ep);
  acceptor_.listen(asio::socket_base::max_listen_connections);
  const std::uint16_t port = acceptor_.local_endpoint().port();
  ctx_.bound = ctx_.options.listen;
  ctx_.bound.port = port;
  accept();
  return port;
}

void WebServer::accept() {
  acceptor_.async_accept([this](beast::error_code ec, asio::ip::tcp::socket socket) {
    if (!ec) start_http_session(ctx_, std::move(socket));
    accept();
  });
}

}  // namespace shake::web
