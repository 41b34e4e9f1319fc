// Every reply's type, by command: ReplyOf<Command::Set> is what the daemon answers `set` with
// and what shakectl reads it as (the envelope around each: reply_envelope.hpp).
#pragma once

#include <tuple>
#include <type_traits>

#include "daemon/protocol/command_table.hpp"
#include "daemon/protocol/file_replies.hpp"
#include "daemon/protocol/immediate_replies.hpp"
#include "daemon/protocol/job_replies.hpp"
#include "daemon/protocol/status_reply.hpp"

namespace shake::protocol {

/// Index i holds the reply of Command(i).
using ReplyTypes =
    std::tuple<StatusReply, SubscribeReply, MonitorReply, HydraulicsReply, SetReply, IdentifyReply,
               PlayReply, CampaignReply, CampaignReply, StopReply, AbortReply, ResetReply,
               SaveFrfReply, LoadFrfReply, LoadReferenceReply, ValveReply, FrictionReply>;
static_assert(std::tuple_size_v<ReplyTypes> == kCommandCount);

template <Command C>
using ReplyOf = std::tuple_element_t<static_cast<std::size_t>(C), ReplyTypes>;

static_assert(std::is_same_v<ReplyOf<Command::Iterate>, ReplyOf<Command::Campaign>>);
static_assert(std::is_same_v<ReplyOf<Command::Valve>, ValveReply>);

}  // namespace shake::protocol
