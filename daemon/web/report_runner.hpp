// Makes a campaign's report with `shakectl report FOLDER`, off the console's thread: a child
// process, waited for on a thread of its own, its result handed back to the io_context.
#pragma once

#include <boost/asio.hpp>
#include <functional>
#include <string>

namespace shake::web {

/// Runs `shakectl report folder`; `done` gets "" or what went wrong (its exit and output).
void make_report(boost::asio::io_context& io, const std::string& shakectl,
                 const std::string& folder, std::function<void(const std::string&)> done);

/// A campaign's folder name as the console accepts it in a URL: letters, digits, '.', '_',
/// '-', not starting with '.'.
bool campaign_name_ok(const std::string& name);

}  // namespace shake::web
