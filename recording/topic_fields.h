// Every field of every Foresight topic, in declaration order, for CSV export: one fields()
// overload per type of the topic table (components/framework/topic_list.h). A new topic is a line of that
// table and its fields() in topic_fields.cpp (a missing one fails to link).
#pragma once

#include "recording.h"
#include "topic_list.h"

namespace foresight::rec {

#define FORESIGHT_FIELDS(Type, Short, Prof) void fields(const foresight_msg_##Type& m, FieldSink& s);
FORESIGHT_TOPICS(FORESIGHT_FIELDS)
#undef FORESIGHT_FIELDS

}  // namespace foresight::rec
