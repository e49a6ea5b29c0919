#pragma once
// What every session shares: configuration, metrics, maps, credentials, the
// surveys in progress, the worker pool and the list of live sessions. Owned by Server;
// outlives every session.
//
// Thread safety: the members are themselves thread-safe (or immutable after
// start: config).

#include <boost/asio/thread_pool.hpp>

#include <memory>

#include "server/authenticator.h"
#include "server/credential_authenticator.h"
#include "server/credential_source.h"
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
  // Stored credentials (null: none, only the configured tokens count) and
  // who checks them (Hello, AdminRequest).
  std::shared_ptr<CredentialSource> credentials;
  std::unique_ptr<Authenticator> authenticator;
  boost::asio::thread_pool workers;

  ServerContext(ServerConfig c, std::shared_ptr<MapSource> source, std::shared_ptr<CredentialSource> stored_credentials,
                std::size_t worker_threads)
      : config(std::move(c)),
        maps(std::move(source)),
        surveys(&metrics.surveys_open),
        credentials(std::move(stored_credentials)),
        authenticator(std::make_unique<CredentialAuthenticator>(config.admin_token, config.robot_token, credentials)),
        workers(worker_threads) {}
};

}  // namespace vlp::server
