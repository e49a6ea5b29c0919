#pragma once
// What every session shares: configuration, metrics, maps, credentials, the
// surveys in progress with their memory budget and checkpoints, the two
// thread pools, the list of live sessions and the robot board (each robot's latest
// position, read by the HTTP side). Owned by Server; outlives every session.
//
//   workers:       positioning (one strand per robot), Hello's building
//                  lookup and credential check, the map check, robots'
//                  learnings.
//   admin_workers: admin requests (map uploads, the survey solver), survey
//                  sessions' frames, survey checkpoints. A pool of its own,
//                  so that a map being solved or stored never holds a
//                  positioning worker and robots keep their latency.
//
// Thread safety: the members are themselves thread-safe (or immutable after
// start: config, hooks).

#include <functional>
#include <memory>

#include <boost/asio/thread_pool.hpp>

#include "server/authenticator.h"
#include "server/building_counters.h"
#include "server/credential_authenticator.h"
#include "server/credential_source.h"
#include "server/credential_throttle.h"
#include "server/learning_saver.h"
#include "server/map_registry.h"
#include "server/metrics.h"
#include "server/mqtt_publisher.h"
#include "server/position_feed.h"
#include "server/robot_continuity.h"
#include "server/robot_board.h"
#include "server/server_config.h"
#include "server/session_registry.h"
#include "server/survey_budget.h"
#include "server/survey_checkpointer.h"
#include "server/survey_registry.h"

namespace vlp::server {

// Test seams, empty in production (like MapStoreOptions::put_step_hook).
struct ServerHooks {
  // Called on the admin pool right before the survey solver runs (after the
  // survey was copied, without its lock).
  std::function<void()> before_survey_solve;
};

struct ServerContext {
  ServerConfig config;
  Metrics metrics;
  BuildingCounters building_counts;  // positions and NoFix answers per building (/metrics)
  MapRegistry maps;
  SessionRegistry sessions;
  RobotBoard robots;  // each robot's latest position, for the HTTP API
  PositionFeed feed;  // the live feed's hub (GET /api/v1/buildings/{b}/feed)
  // Positions to an MQTT broker; null unless mqtt.enabled (made by
  // Server::start, ended by Server::wait once the workers are done).
  std::unique_ptr<MqttPublisher> mqtt;
  SurveyBudget survey_budget;  // one memory budget across all surveys
  SurveyRegistry surveys;      // one survey per building (survey_registry.h)
  SurveyCheckpointer survey_checkpoints;
  LearningSaver learnings;  // robots' self-calibration on its way to the store
  RobotContinuity continuity;  // positioning kept across a robot's reconnect
  // Stored credentials (null: none, only the configured tokens count) and
  // who checks them (Hello, AdminRequest).
  std::shared_ptr<CredentialSource> credentials;
  std::unique_ptr<Authenticator> authenticator;
  ServerHooks hooks;
  CredentialThrottle credential_throttle;  // wrong credentials per source address
  boost::asio::thread_pool workers;
  boost::asio::thread_pool admin_workers;

  ServerContext(ServerConfig c, std::shared_ptr<MapSource> source, std::shared_ptr<CredentialSource> stored_credentials,
                std::size_t worker_threads)
      : config(std::move(c)),
        maps(std::move(source)),
        feed(FeedLimits{config.feed_rate_hz}, &metrics),
        survey_budget(config.survey_memory_budget_bytes, config.survey_max_bytes),
        surveys(SurveyEnvironment{&survey_budget, {}}, &metrics.surveys_open),
        survey_checkpoints(surveys, maps, metrics),
        continuity(&metrics.robot_pipelines_parked),
        credentials(std::move(stored_credentials)),
        authenticator(std::make_unique<CredentialAuthenticator>(config.admin_token, config.robot_token, credentials)),
        credential_throttle(config.credential_throttle),
        workers(worker_threads),
        admin_workers(config.admin_threads) {}
};

}  // namespace vlp::server
