// Tests of the recording library: the topic table, and decoding of CDR bytes checked against
// Cyclone's own serializer. recorded_run_test.cpp checks the recorder process and the tools on a
// real run.
#include <dds/ddsi/ddsi_cdrstream.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "mcap.h"
#include "recording.h"
#include "recording_tools.h"

namespace fs = std::filesystem;
using namespace foresight;

namespace {

// CDR bytes of a sample as Cyclone's serializer writes them (XCDR1 little endian, with header).
std::vector<uint8_t> cyclone_cdr(const rec::TopicInfo& t, const void* sample) {
  dds_ostream_t os;
  dds_ostream_init(&os, 0, 1);
  dds_stream_write(&os, static_cast<const char*>(sample), t.desc->m_ops);
  std::vector<uint8_t> out(4 + os.m_index, 0);
  out[1] = 0x01;  // CDR_LE
  std::memcpy(out.data() + 4, os.m_buffer, os.m_index);
  dds_ostream_fini(&os);
  return out;
}

}  // namespace

TEST(Topics, EveryTopicHasItsTypeAndItsIdlSchema) {
  ASSERT_EQ(rec::topics().size(), 10u);
  for (const auto& t : rec::topics()) {
    EXPECT_NE(t.desc, nullptr);
    const mcap::Schema s = rec::schema_for(t);
    EXPECT_EQ(s.encoding, "omgidl");
    const std::string type = std::string(t.type_name).substr(std::string("foresight::msg::").size());
    EXPECT_NE(s.data.find("struct " + type + " "), std::string::npos) << type;
    EXPECT_EQ(rec::find_topic(t.short_name), &t);
    EXPECT_EQ(rec::find_topic(t.topic), &t);
  }
  EXPECT_EQ(rec::find_topic("nope"), nullptr);
}

TEST(Cdr, DecodingCyclonesBytesGivesBackTheSampleWithItsSequence) {
  foresight_msg_Reference ref{};
  ref.robot_id = 3;
  ref.seq = 1234;
  ref.stamp_ns = 1234000000;
  ref.sample_period_s = 0.001;
  ref.contact_expected = true;
  foresight_msg_ReferenceSample hs[3];
  for (int i = 0; i < 3; ++i) hs[i] = {{0.3 + i, -0.05 * i}, {0.1 * i, 0.2}, 10.0 * i};
  ref.horizon._buffer = hs;
  ref.horizon._length = ref.horizon._maximum = 3;
  const rec::TopicInfo& t = *rec::find_topic("reference");
  const auto bytes = cyclone_cdr(t, &ref);
  rec::Sample s(t);
  ASSERT_TRUE(s.decode(bytes.data(), bytes.size()));
  const auto& got = s.as<foresight_msg_Reference>();
  EXPECT_EQ(got.seq, 1234u);
  EXPECT_EQ(t.seq(s.get()), 1234u);
  EXPECT_EQ(t.stamp_ns(s.get()), 1234000000);
  ASSERT_EQ(got.horizon._length, 3u);
  EXPECT_EQ(got.horizon._buffer[2].pos_m[0], 2.3);
  EXPECT_EQ(got.horizon._buffer[2].force_n, 20.0);
  EXPECT_TRUE(got.contact_expected);
  // Decoding again reuses the sample (the previous sequence is freed).
  ASSERT_TRUE(s.decode(bytes.data(), bytes.size()));
  EXPECT_EQ(s.as<foresight_msg_Reference>().horizon._buffer[1].vel_m_s[1], 0.2);
  // Cut bytes are refused, not read past.
  EXPECT_FALSE(s.decode(bytes.data(), bytes.size() - 9));
  EXPECT_FALSE(s.decode(bytes.data(), 3));
}

TEST(Cdr, HealthStringsAndBooleansRoundTrip) {
  foresight_msg_Health h{};
  h.robot_id = 1;
  std::strcpy(h.component, "plant");
  h.seq = 7;
  h.state = 3;
  h.last_seq = 8000;
  std::strcpy(h.message, "done");
  const rec::TopicInfo& t = *rec::find_topic("health");
  const auto bytes = cyclone_cdr(t, &h);
  rec::Sample s(t);
  ASSERT_TRUE(s.decode(bytes.data(), bytes.size()));
  EXPECT_STREQ(s.as<foresight_msg_Health>().component, "plant");
  EXPECT_STREQ(s.as<foresight_msg_Health>().message, "done");
  EXPECT_EQ(s.as<foresight_msg_Health>().last_seq, 8000u);
}

TEST(Textproto, NumbersAreFoundByFieldName) {
  const std::string t = "arm {\n  l1_m: 0.25\n  l2_m: 3e-1\n}\nenvironment { wall_x_m: 0.4 }\n";
  EXPECT_EQ(rec::textproto_number(t, "l1_m", 0), 0.25);
  EXPECT_EQ(rec::textproto_number(t, "l2_m", 0), 0.3);
  EXPECT_EQ(rec::textproto_number(t, "x_m", -1), -1);
}

