#pragma once
// What every session shares: configuration, metrics, maps, the surveys in
// progress, the worker pool and the list of live sessions. Owned by Server;
// outlives every session.
//
// Thread safety: the members are themselves thread-safe (or immutable after
// start: config).

#include <boost/asio/thread_pool.hpp>

#include "server/credential_throttle.h"
#include "server/learning_saver.h"
#include "server/map_registry.h"
#include "server/metrics.h"
#include "server/server_config.h"
#include "server/session_registry.h"
#include "server/survey_registry.h"

namespace vlp::server {

struct ServerContext {
  ServerConfig config;
  Metrics metrics;
  MapRegistry maps;
  SessionRegistry sessions;
  SurveyRegistry surveys;  // one survey per building (survey_registry.h)
  LearningSaver learnings;  // robots' self-calibration on its way to the store
  CredentialThrottle credential_throttle;  // wrong credentials per source address
  boost::asio::thread_pool workers;

  ServerContext(ServerConfig c, std::shared_ptr<MapSource> source, std::size_t worker_threads)
      : config(std::move(c)),
        maps(std::move(source)),
        surveys(&metrics.surveys_open),
        credential_throttle(config.credential_throttle),
        workers(worker_threads) {}
};

}  // namespace vlp::server
