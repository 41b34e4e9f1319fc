// A page's live feed: one WebSocket per tab. The hub delivers into a bounded queue (scope
// frames dropped and counted past 1 MiB, only the latest status kept, events and replies
// past 2 MiB close the connection), so a tab that stops reading costs the console a bounded
// amount of memory and never slows the others.
#pragma once

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

#include "daemon/web/sessions.hpp"
#include "daemon/web/web_server.hpp"

namespace shake::web {

inline constexpr std::size_t kWsDroppableBytes = 1U << 20U;
inline constexpr std::size_t kWsReliableBytes = 2U << 20U;
inline constexpr std::size_t kWsSocketBuffer = 256U << 10U;

void start_ws_session(ServerContext& ctx, boost::beast::tcp_stream stream,
                      boost::beast::http::request<boost::beast::http::string_body> request,
                      const Session& session, std::string peer);

}  // namespace shake::web
