#include "server/mqtt_publisher.h"

#include <algorithm>
#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>
#include <string>
#include <vector>

#include <mosquitto.h>
#include <spdlog/spdlog.h>

#include "server/mqtt_outbox.h"
#include "server/mqtt_topic.h"

namespace vlp::server {

using Clock = std::chrono::steady_clock;

struct MqttPublisher::Shared {
  Shared(const MqttSettings& s, std::string pw, std::shared_ptr<MqttCounters> c)
      : settings(s), password(std::move(pw)), counters(c), outbox(s.rate_hz, kMaxMqttQueuedPositions, std::move(c)) {}

  // Sleeps for `d` or until stop; whether to stop.
  bool sleep_or_stop(Clock::duration d) {
    std::unique_lock lock(mutex);
    return wake.wait_for(lock, d, [&] { return stop; });
  }
  bool stopping() {
    std::lock_guard lock(mutex);
    return stop;
  }

  const MqttSettings settings;
  const std::string password;
  const std::shared_ptr<MqttCounters> counters;
  MqttOutbox outbox;
  std::mutex mutex;
  std::condition_variable wake;  // stop was asked for, or the thread is done
  bool stop = false;             // guarded by mutex
  bool done = false;             // guarded by mutex
};

namespace {

// One connection attempt's client: a fresh one each time, so that nothing
// queued for an earlier connection is sent after an outage.
struct Connection {
  ~Connection() {
    if (mosq) mosquitto_destroy(mosq);
  }
  mosquitto* mosq = nullptr;
  Clock::time_point opened;
  bool accepted = false;   // the broker's CONNACK said yes
  bool announced = false;  // ... and the publisher has taken note
  int refused_code = 0;    // the CONNACK's code when it said no
  // Published but not yet written (QoS 0) or acknowledged (QoS 1); signed:
  // a QoS 0 message can be written, and counted off, inside mosquitto_publish.
  std::int64_t in_flight = 0;
};

void on_connect(mosquitto*, void* user, int code) {
  auto* c = static_cast<Connection*>(user);
  c->accepted = code == 0;
  c->refused_code = code;
}

void on_publish(mosquitto*, void* user, int) { --static_cast<Connection*>(user)->in_flight; }

std::string describe(int rc) {
  if (rc == MOSQ_ERR_ERRNO) return std::strerror(errno);
  return mosquitto_strerror(rc);
}

bool connection_error(int rc) {
  return rc == MOSQ_ERR_NO_CONN || rc == MOSQ_ERR_CONN_LOST || rc == MOSQ_ERR_ERRNO || rc == MOSQ_ERR_KEEPALIVE;
}

// The publisher's thread: the connection's states, the back-off and the
// outage log.
class Runner {
 public:
  explicit Runner(std::shared_ptr<MqttPublisher::Shared> shared)
      : s_(std::move(shared)), m_(s_->settings), where_(m_.host + ":" + std::to_string(m_.port)) {}

  void run() {
    while (!s_->stopping()) {
      if (!conn_) {
        idle();
        continue;
      }
      if (conn_->accepted && !conn_->announced) accepted();
      if (conn_->announced) {
        if (!publish_due()) continue;
      } else if (Clock::now() - conn_->opened > kMqttConnackTimeout) {
        lost("no CONNACK within " + std::to_string(kMqttConnackTimeout.count()) + " s");
        continue;
      }
      const int rc = mosquitto_loop(conn_->mosq, static_cast<int>(kMqttTickInterval.count()), 1);
      if (rc == MOSQ_ERR_CONN_REFUSED || (!conn_->accepted && conn_->refused_code != 0)) {
        lost(std::string("the broker refused the connection: ") + mosquitto_connack_string(conn_->refused_code));
      } else if (rc != MOSQ_ERR_SUCCESS) {
        lost(describe(rc));
      }
    }
    if (conn_ && conn_->announced) mosquitto_disconnect(conn_->mosq);
    conn_.reset();
    s_->counters->connected.store(0, std::memory_order_relaxed);
  }

 private:
  // No connection: what is due is dropped (stale by the time one is back),
  // and the next attempt waits for its time.
  void idle() {
    const auto now = Clock::now();
    const std::vector<MqttPosition> due = s_->outbox.take(now.time_since_epoch(), kMaxMqttQueuedPositions);
    count_mqtt_drops(*s_->counters, MqttDropReason::kDisconnected, due.size());
    if (now < next_attempt_) {
      s_->sleep_or_stop(std::min<Clock::duration>(kMqttTickInterval, next_attempt_ - now));
      return;
    }
    connect();
  }

  void connect() {
    auto c = std::make_unique<Connection>();
    c->mosq = mosquitto_new(m_.client_id.empty() ? nullptr : m_.client_id.c_str(), /*clean_session=*/true, c.get());
    if (!c->mosq) return failed(std::string("cannot make a client: ") + std::strerror(errno));
    mosquitto_connect_callback_set(c->mosq, on_connect);
    mosquitto_publish_callback_set(c->mosq, on_publish);
    mosquitto_int_option(c->mosq, MOSQ_OPT_SEND_MAXIMUM, static_cast<int>(kMaxMqttInFlight));
    // Small messages that are due now: no Nagle delay.
    mosquitto_int_option(c->mosq, MOSQ_OPT_TCP_NODELAY, 1);
    int rc = MOSQ_ERR_SUCCESS;
    if (!m_.username.empty()) {
      rc = mosquitto_username_pw_set(c->mosq, m_.username.c_str(),
                                     m_.password_file.empty() ? nullptr : s_->password.c_str());
      if (rc != MOSQ_ERR_SUCCESS) return failed("mqtt.username: " + describe(rc));
    }
    if (!m_.ca_file.empty()) {
      rc = mosquitto_tls_set(c->mosq, m_.ca_file.c_str(), nullptr, nullptr, nullptr, nullptr);
      if (rc != MOSQ_ERR_SUCCESS) return failed("mqtt.ca_file " + m_.ca_file + ": " + describe(rc));
    }
    rc = mosquitto_connect(c->mosq, m_.host.c_str(), m_.port, static_cast<int>(m_.keepalive_s));
    if (rc != MOSQ_ERR_SUCCESS) return failed(describe(rc));
    c->opened = Clock::now();
    conn_ = std::move(c);
  }

  void accepted() {
    conn_->announced = true;
    s_->counters->connects.fetch_add(1, std::memory_order_relaxed);
    s_->counters->connected.store(1, std::memory_order_relaxed);
    delay_ = kMqttFirstReconnectDelay;
    if (outage_) {
      spdlog::info("MQTT: connected to the broker at {} again, after {} failed attempt(s) over {:.1f} s", where_,
                   failed_attempts_, std::chrono::duration<double>(Clock::now() - outage_began_).count());
    } else {
      spdlog::info("MQTT: connected to the broker at {}; positions go to {}/<building>/<robot>/pose, QoS {}, at "
                   "most {} Hz per robot",
                   where_, m_.topic_prefix, m_.qos, m_.rate_hz);
    }
    outage_ = false;
  }

  // Publishes what is due, as far as the in-flight bound lets it; false if
  // the connection was lost on the way.
  bool publish_due() {
    const auto room = static_cast<std::int64_t>(kMaxMqttInFlight) - conn_->in_flight;
    if (room <= 0) return true;
    std::vector<MqttPosition> due =
        s_->outbox.take(Clock::now().time_since_epoch(), static_cast<std::size_t>(room));
    for (std::size_t i = 0; i < due.size(); ++i) {
      const MqttPosition& p = due[i];
      const std::string topic = mqtt_pose_topic(m_.topic_prefix, p.robot.building, p.robot.robot_id);
      const std::string payload = feed_position_json(p.robot, p.position);
      ++conn_->in_flight;
      const int rc = mosquitto_publish(conn_->mosq, nullptr, topic.c_str(), static_cast<int>(payload.size()),
                                       payload.data(), static_cast<int>(m_.qos), /*retain=*/false);
      if (rc == MOSQ_ERR_SUCCESS) {
        s_->counters->published.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      --conn_->in_flight;
      if (connection_error(rc)) {
        count_mqtt_drops(*s_->counters, MqttDropReason::kDisconnected, due.size() - i);
        lost(describe(rc));
        return false;
      }
      count_mqtt_drops(*s_->counters, MqttDropReason::kPublishError, 1);
      spdlog::debug("MQTT: a position of robot '{}' was not published: {}", p.robot.robot_id, describe(rc));
    }
    return true;
  }

  void failed(const std::string& why) {
    s_->counters->connect_failures.fetch_add(1, std::memory_order_relaxed);
    begin_outage("cannot connect to the broker at " + where_ + " (" + why + ")");
    ++failed_attempts_;
    retry_later();
  }

  void lost(const std::string& why) {
    const bool was_accepted = conn_->announced;
    conn_.reset();
    if (!was_accepted) return failed(why);
    s_->counters->connected.store(0, std::memory_order_relaxed);
    begin_outage("lost the connection to the broker at " + where_ + " (" + why + ")");
    retry_later();
  }

  // Logged once per outage, not per attempt (the metrics count attempts).
  void begin_outage(const std::string& what) {
    if (outage_) return;
    outage_ = true;
    failed_attempts_ = 0;
    outage_began_ = Clock::now();
    spdlog::warn("MQTT: {}; positions are dropped until it is back (vlp_mqtt_dropped_total{{reason=\"disconnected\"}}); "
                 "retrying after {} s, doubling up to {} s; logged again once connected",
                 what, delay_.count(), m_.reconnect_max_s);
  }

  void retry_later() {
    next_attempt_ = Clock::now() + delay_;
    delay_ = std::min<std::chrono::seconds>(2 * delay_, std::chrono::seconds(m_.reconnect_max_s));
  }

  const std::shared_ptr<MqttPublisher::Shared> s_;
  const MqttSettings& m_;
  const std::string where_;
  std::unique_ptr<Connection> conn_;
  std::chrono::seconds delay_ = kMqttFirstReconnectDelay;
  Clock::time_point next_attempt_{};
  bool outage_ = false;
  std::uint64_t failed_attempts_ = 0;
  Clock::time_point outage_began_{};
};

Expected<std::string> read_password(const std::string& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return make_error(ErrorCode::kIoError, "mqtt.password_file " + path + ": " + ec.message());
  if (size > kMaxMqttPasswordBytes) {
    return make_error(ErrorCode::kLimitExceeded, "mqtt.password_file " + path + " is " + std::to_string(size) +
                                                     " bytes, above " + std::to_string(kMaxMqttPasswordBytes));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(ErrorCode::kIoError, "mqtt.password_file " + path + ": cannot open it");
  std::string password((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // One line, as `echo secret > file` writes it.
  while (!password.empty() && (password.back() == '\n' || password.back() == '\r')) password.pop_back();
  if (password.empty()) return make_error(ErrorCode::kInvalidArgument, "mqtt.password_file " + path + " is empty");
  return password;
}

}  // namespace

Status check_mqtt_files(const MqttSettings& settings) {
  if (!settings.password_file.empty()) {
    if (Expected<std::string> read = read_password(settings.password_file); !read) return read.error();
  }
  if (!settings.ca_file.empty() && !std::ifstream(settings.ca_file)) {
    return make_error(ErrorCode::kIoError,
                      "mqtt.ca_file " + settings.ca_file + ": cannot read it (" + std::strerror(errno) + ")");
  }
  return Status::Ok();
}

Expected<std::unique_ptr<MqttPublisher>> MqttPublisher::start(const MqttSettings& settings,
                                                              std::shared_ptr<MqttCounters> counters) {
  // Once per process; never undone (other clients may come and go).
  static const int initialised = mosquitto_lib_init();
  if (initialised != MOSQ_ERR_SUCCESS) {
    return make_error(ErrorCode::kIoError, "MQTT: libmosquitto cannot start: " + describe(initialised));
  }
  if (Status s = check_mqtt_files(settings); !s) return s.error();
  std::string password;
  if (!settings.password_file.empty()) {
    Expected<std::string> read = read_password(settings.password_file);
    if (!read) return read.error();
    password = std::move(*read);
  }
  auto shared = std::make_shared<Shared>(settings, std::move(password), std::move(counters));
  std::unique_ptr<MqttPublisher> publisher(new MqttPublisher(shared));
  publisher->thread_ = std::thread([shared] {
    Runner(shared).run();
    std::lock_guard lock(shared->mutex);
    shared->done = true;
    shared->wake.notify_all();
  });
  return publisher;
}

MqttPublisher::MqttPublisher(std::shared_ptr<Shared> shared) : shared_(std::move(shared)) {}

MqttPublisher::~MqttPublisher() {
  bool done = false;
  {
    std::unique_lock lock(shared_->mutex);
    shared_->stop = true;
    shared_->wake.notify_all();
    done = shared_->wake.wait_for(lock, kMqttStopTimeout, [&] { return shared_->done; });
  }
  if (done) {
    thread_.join();
    return;
  }
  spdlog::warn("MQTT: the publisher is still connecting to the broker at {}:{} after {} s; not waited for",
               shared_->settings.host, shared_->settings.port, kMqttStopTimeout.count());
  thread_.detach();
}

void MqttPublisher::position(const FeedRobot& robot, const LatestPosition& position, std::chrono::nanoseconds now) {
  shared_->outbox.position(robot, position, now);
}

void MqttPublisher::session_left(std::uint64_t session_id) { shared_->outbox.session_left(session_id); }

}  // namespace vlp::server
