// The live feed's hub without a socket: the rate limit against analytic
// timing on an injected clock, the bounded queue's drop, one building's
// messages never reaching another's subscribers, the snapshot first, joins,
// leaves and map versions.
#include "server/position_feed.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace vlp::server {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

LatestPosition at(double x_m, TimeNs t_ns) {
  LatestPosition p;
  p.t_ns = t_ns;
  p.fix.pose.x_m = x_m;
  p.fix.source = FixSource::kVlp;
  p.fix.led_ids = {4, 11};
  p.map_version = 3;
  p.answered_unix_ns = 1'765'960'000'000'000'000 + t_ns;
  return p;
}

std::vector<json> parsed(FeedSubscription& s) {
  std::vector<json> out;
  for (const FeedMessage& m : s.take()) out.push_back(json::parse(*m));
  return out;
}

std::vector<json> of_type(const std::vector<json>& messages, const std::string& type) {
  std::vector<json> out;
  for (const json& m : messages) {
    if (m["type"] == type) out.push_back(m);
  }
  return out;
}

struct Hub {
  explicit Hub(FeedLimits limits = {}) : feed(limits, &metrics) {}
  std::shared_ptr<FeedSubscription> subscribe(const std::string& building) {
    std::string refusal;
    auto s = feed.subscribe(building, R"({"version":1,"type":"snapshot"})", refusal);
    EXPECT_TRUE(s) << refusal;
    return s;
  }
  Metrics metrics;
  PositionFeed feed;
};

const FeedRobot kR1{"lab", "r1", 7};

TEST(PositionFeedTest, ThirtyHertzIsSentAtTheRateWithTheNewestAtEachIntervalsEnd) {
  Hub hub(FeedLimits{10.0});
  auto s = hub.subscribe("lab");
  // 30 Hz for 3 s, the ticker every 10 ms between frames.
  const std::chrono::nanoseconds frame = std::chrono::nanoseconds(1s) / 30;
  std::vector<double> sent_x;
  for (int i = 0; i < 90; ++i) {
    const auto now = frame * i;
    hub.feed.position(kR1, at(i, now.count()), now);
    for (auto tick = now; tick < now + frame; tick += 10ms) hub.feed.flush_due(tick);
  }
  for (const json& m : of_type(parsed(*s), "position")) sent_x.push_back(m["pose"]["x_m"].get<double>());
  // Frames 0, 3, 6, ...: 100 ms apart exactly, each the newest at its time.
  ASSERT_EQ(sent_x.size(), 30u);
  for (std::size_t k = 0; k < sent_x.size(); ++k) EXPECT_DOUBLE_EQ(sent_x[k], 3.0 * static_cast<double>(k));
}

TEST(PositionFeedTest, APositionInsideTheIntervalIsSentWhenItEndsAndNeverBefore) {
  Hub hub(FeedLimits{10.0});
  auto s = hub.subscribe("lab");
  s->take();  // the snapshot
  hub.feed.position(kR1, at(1, 0), 0ms);
  hub.feed.position(kR1, at(2, 40), 40ms);
  hub.feed.position(kR1, at(3, 70), 70ms);  // replaces 2
  hub.feed.flush_due(99ms);
  auto first = parsed(*s);
  ASSERT_EQ(first.size(), 1u);
  EXPECT_EQ(first[0]["pose"]["x_m"], 1.0);
  hub.feed.flush_due(100ms);
  auto second = parsed(*s);
  ASSERT_EQ(second.size(), 1u) << "the robot stopped; its last position still goes out";
  EXPECT_EQ(second[0]["pose"]["x_m"], 3.0);
  hub.feed.flush_due(500ms);
  EXPECT_TRUE(s->take().empty()) << "nothing pending";
}

TEST(PositionFeedTest, MessagesCarryTheDocumentedFields) {
  Hub hub;
  auto s = hub.subscribe("lab");
  hub.feed.session_joined(kR1, 5);
  hub.feed.position(kR1, at(1.5, 123), 0ms);
  hub.feed.session_left(kR1, 9);
  const std::vector<json> m = parsed(*s);
  ASSERT_EQ(m.size(), 4u);
  EXPECT_EQ(m[0]["type"], "snapshot");
  EXPECT_EQ(m[1]["type"], "session_joined");
  EXPECT_EQ(m[1]["connected_unix_ns"], 5);
  const json& p = m[2];
  EXPECT_EQ(p["version"], kFeedVersion);
  EXPECT_EQ(p["type"], "position");
  EXPECT_EQ(p["building"], "lab");
  EXPECT_EQ(p["robot_id"], "r1");
  EXPECT_EQ(p["session_id"], "7");
  EXPECT_EQ(p["t_ns"], 123);
  EXPECT_EQ(p["pose"]["x_m"], 1.5);
  EXPECT_EQ(p["covariance"].size(), 36u);
  EXPECT_EQ(p["source"], "vlp");
  EXPECT_EQ(p["led_ids"], json::array({4, 11}));
  EXPECT_EQ(p["map_version"], 3);
  EXPECT_EQ(p["answered_unix_ns"], at(0, 123).answered_unix_ns);
  EXPECT_EQ(m[3]["type"], "session_left");
  EXPECT_EQ(m[3]["left_unix_ns"], 9);
}

TEST(PositionFeedTest, ALeaveSendsThePendingPositionFirst) {
  Hub hub(FeedLimits{1.0});
  auto s = hub.subscribe("lab");
  s->take();
  hub.feed.position(kR1, at(1, 0), 0ms);
  hub.feed.position(kR1, at(2, 10), 10ms);  // pending for 990 ms more
  hub.feed.session_left(kR1, 20);
  const std::vector<json> m = parsed(*s);
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m[1]["pose"]["x_m"], 2.0);
  EXPECT_EQ(m[2]["type"], "session_left");
}

TEST(PositionFeedTest, ABuildingsMessagesReachOnlyItsSubscribers) {
  Hub hub;
  auto lab = hub.subscribe("lab");
  auto hall = hub.subscribe("hall");
  hub.feed.position(kR1, at(1, 0), 0ms);
  hub.feed.session_joined(FeedRobot{"hall", "h1", 8}, 1);
  const auto in_lab = parsed(*lab);
  const auto in_hall = parsed(*hall);
  ASSERT_EQ(in_lab.size(), 2u);
  EXPECT_EQ(in_lab[1]["robot_id"], "r1");
  ASSERT_EQ(in_hall.size(), 2u);
  EXPECT_EQ(in_hall[1]["robot_id"], "h1");
}

TEST(PositionFeedTest, ASnapshotComesFirstAndSubscribersAreCapped) {
  Hub hub(FeedLimits{10.0, 2});
  auto a = hub.subscribe("lab");
  auto b = hub.subscribe("lab");
  std::string refusal;
  EXPECT_FALSE(hub.feed.subscribe("lab", "{}", refusal));
  EXPECT_NE(refusal.find("2 subscribers"), std::string::npos) << refusal;
  EXPECT_EQ(hub.metrics.feed_subscribers.load(), 2u);
  hub.feed.unsubscribe(a);
  EXPECT_EQ(hub.feed.subscribers(), 1u);
  EXPECT_EQ(hub.metrics.feed_subscribers.load(), 1u);
  EXPECT_TRUE(hub.feed.subscribe("lab", "{}", refusal));
  const auto messages = parsed(*b);
  ASSERT_EQ(messages.size(), 1u);
  EXPECT_EQ(messages[0]["type"], "snapshot");
}

TEST(PositionFeedTest, ASubscriberThatDoesNotTakeIsDroppedAtItsBoundAndOthersCarryOn) {
  Hub hub(FeedLimits{100.0, 8, 5, 1 << 20});
  auto slow = hub.subscribe("lab");
  auto quick = hub.subscribe("lab");
  int woken = 0;
  slow->set_wake([&] { ++woken; });
  for (int i = 0; i < 10; ++i) {
    hub.feed.position(FeedRobot{"lab", "r" + std::to_string(i), 1}, at(i, 0), 0ms);
    quick->take();
  }
  ASSERT_TRUE(slow->dropped());
  EXPECT_NE(slow->dropped()->find("too slow"), std::string::npos) << *slow->dropped();
  EXPECT_TRUE(slow->take().empty()) << "its queue is freed";
  EXPECT_FALSE(quick->dropped());
  EXPECT_EQ(hub.metrics.feed_dropped_by_reason[0].load(), 1u) << "counted once";
  hub.feed.wake_ready();
  hub.feed.wake_ready();
  EXPECT_EQ(woken, 1) << "woken once for the drop";
}

TEST(PositionFeedTest, TheByteBoundDropsToo) {
  Hub hub(FeedLimits{100.0, 8, 1000, 600});
  auto s = hub.subscribe("lab");
  for (int i = 0; i < 3 && !s->dropped(); ++i) hub.feed.position(FeedRobot{"lab", "r" + std::to_string(i), 1}, at(i, 0), 0ms);
  EXPECT_TRUE(s->dropped()) << "three positions are over 600 bytes";
}

TEST(PositionFeedTest, MapVersionChangesAreSentToTheirBuilding) {
  Hub hub;
  hub.feed.maps_seen({MapVersionInfo{"lab", 1, 2, 0}, MapVersionInfo{"hall", 4, 2, 0}});
  auto s = hub.subscribe("lab");
  s->take();
  hub.feed.maps_seen({MapVersionInfo{"lab", 1, 2, 0}, MapVersionInfo{"hall", 5, 2, 0}});
  EXPECT_TRUE(s->take().empty()) << "another building's change";
  hub.feed.maps_seen({MapVersionInfo{"lab", 2, 2, 0}});
  hub.feed.maps_seen({});
  const auto m = parsed(*s);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0]["type"], "map_version");
  EXPECT_EQ(m[0]["map_version"], 2);
  EXPECT_EQ(m[1]["map_version"], 0) << "the map is gone";
}

TEST(PositionFeedTest, WithoutSubscribersNothingIsKept) {
  Hub hub;
  hub.feed.position(kR1, at(1, 0), 0ms);
  auto s = hub.subscribe("lab");
  hub.feed.flush_due(1s);
  EXPECT_EQ(parsed(*s).size(), 1u) << "only the snapshot";
  EXPECT_EQ(hub.metrics.feed_messages.load(), 0u);
}

}  // namespace
}  // namespace vlp::server
