#pragma once
// The outcome of every SDK call and of every server reply. One value per
// vlp.v1.ResultCode of the wire protocol, with the same name
// (RESULT_CODE_UNKNOWN_BUILDING <-> Result::kUnknownBuilding), so firmware
// switches on the same list the server answers with.

#include <vlp/export.h>

namespace vlp::sdk {

enum class Result {
  kUnspecified,
  kOk,
  // Framing and encoding of a message.
  kBadMagic,
  kUnsupportedVersion,
  kMessageTooLarge,
  kUnknownMessageType,
  kMalformedMessage,
  kTruncatedMessage,
  // Session.
  kHandshakeRequired,
  kAlreadyHandshaken,
  kAuthenticationFailed,
  kUnknownBuilding,
  kInvalidCamera,
  kTooManyConnections,
  kIdleTimeout,
  kShuttingDown,
  // Sensor data.
  kBadImage,
  kImageTooLarge,
  kInvalidValue,
  kTimestampOutOfOrder,
  kFrameDropped,
  // Maps and administration.
  kInvalidMap,
  kMapNotFound,
  kPermissionDenied,
  // Client side: never sent by the server.
  kConnectionFailed,
  kNotConnected,
  kTimeout,
  kQueueFull,
  kInvalidArgument,
  kInternal,
  // Surveys (sent by the server, listed after the client-side codes because
  // the wire added it later).
  kSurveyFull,
  // The robot's new connection continues this session (fatal for the old one).
  kSessionReplaced,
  // Client side, TLS (listed last because the wire added them later): the
  // TLS handshake failed (a server that does not speak TLS 1.3, e.g. a
  // plain-TCP one), or a certificate was refused: the server's (not from
  // ClientConfig::tls.ca_file, not naming the server, expired) or this
  // client's (a server that requires one). ConnectionStatus::message names
  // the reason. Neither is retried any sooner than a connection failure:
  // both need a configuration change on one side.
  kTlsFailed,
  kCertificateRejected,
  // The server's map store is full (an admin request, e.g. a map upload):
  // nothing was written; retry once the operator has freed space.
  kStorageFull,
};

// A short English description, e.g. "unknown building". Never null.
VLP_SDK_EXPORT const char* to_string(Result result);

}  // namespace vlp::sdk
