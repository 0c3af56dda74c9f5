#pragma once
// Both ends of a map transfer over LCM (lcmtypes/README.md, "Map download and upload"), for
// either direction: the server serving robots (channels::kMapDownload, signed by a server
// key) and the rig uploading to the server (channels::kMapUpload, signed by a rig key).
//
// MapPublisher announces one payload with a signed manifest at a fixed rate and answers
// chunk requests within a rate limit. MapReceiver verifies the manifest (signature and role,
// replay, freshness, sizes), asks for the missing chunks at most once per request period,
// drops a chunk whose hash is not the manifest's, and hands over a map only when the whole
// payload's SHA-256 and size match. Stateless: lost packets only cost a period.
#include <lcm/lcm-cpp.hpp>

#include <cstdint>
#include <optional>
#include <string>

#include "core/bridge/auth.h"
#include "core/bridge/channels.h"
#include "core/common/counters.h"
#include "core/fleet/map_payload.h"

namespace sonarfleet::bridge {

struct MapPublisherOptions {
  double manifest_period_s = 1.0;
  int max_chunks_per_second = 200;  // 200 x 60 kB = 12 MB/s at most
};

class MapPublisher {
 public:
  // `signer` may be null: then nothing is published (no key to sign with).
  MapPublisher(lcm::LCM& lcm, const channels::MapTransferChannels& channels, Signer* signer,
               const MapPublisherOptions& options = {});
  ~MapPublisher();
  MapPublisher(const MapPublisher&) = delete;
  MapPublisher& operator=(const MapPublisher&) = delete;

  // Serves `payload` from now on (announced at the next Tick); pending chunk requests of the
  // previous payload are dropped.
  void Serve(fleet::MapPayload payload);
  bool serving() const { return !payload_.chunks.empty(); }
  int64_t version() const { return payload_.description.version; }
  const fleet::MapPayload& payload() const { return payload_; }
  // Publishes the manifest when due and the queued chunks within the rate limit.
  void Tick(int64_t utime);
  const Counters& rejected() const { return rejected_; }
  int64_t chunks_sent() const { return chunks_sent_; }

 private:
  void OnRequest(const lcm::ReceiveBuffer* rbuf, const std::string& channel);

  lcm::LCM& lcm_;
  channels::MapTransferChannels channels_;
  Signer* signer_;
  MapPublisherOptions options_;
  lcm::Subscription* subscription_ = nullptr;
  fleet::MapPayload payload_;
  std::vector<int32_t> queue_;  // FIFO of chunk indices, sent from queue_head_
  size_t queue_head_ = 0;
  std::vector<char> queued_;
  Counters rejected_;
  int64_t next_manifest_ = 0;
  int64_t budget_utime_ = 0;
  double budget_ = 0.0;
  int64_t chunks_sent_ = 0;
};

struct MapReceiverOptions {
  security::KeyRole signer_role = security::KeyRole::kServer;  // who must have signed the manifest
  security::ReplayGuardOptions replay;
  std::string requester_id;        // map_request_t.robot_id ("" for the server)
  double request_period_s = 1.0;   // at most one request per period
  double timeout_s = 30.0;         // no chunk for this long: the transfer is dropped ("timeout")
  int64_t max_raw_bytes = 100'000'000;  // cells; larger maps are refused ("too_large")
  // Only a manifest of exactly have_version + 1 is taken (the server's rule for uploads);
  // otherwise any version above have_version.
  bool require_next_version = false;
};

struct ReceivedMap {
  fleet::MapPayload payload;  // as received: chunks, manifest's description and hashes
  grid::OccupancyGrid grid;
  int32_t key_id = 0;  // who signed the manifest
};

class MapReceiver {
 public:
  MapReceiver(lcm::LCM& lcm, const channels::MapTransferChannels& channels, security::Keyring keys,
              const MapReceiverOptions& options = {});
  ~MapReceiver();
  MapReceiver(const MapReceiver&) = delete;
  MapReceiver& operator=(const MapReceiver&) = delete;

  // The version the owner has (0: none) and its payload hash: manifests of it are repeats
  // (ignored, counted as "repeat" in events()), older ones are refused ("old_version").
  void SetHave(int64_t version, const security::Digest& sha256);
  int64_t have_version() const { return have_version_; }
  // Requests missing chunks when due, drops a stalled transfer; returns the map when one
  // completed since the last call (then have_version() is its version). `utime` is the
  // receiver's clock, also the one freshness is judged by.
  std::optional<ReceivedMap> Tick(int64_t utime);
  // The version being assembled (0: none) and how many of its chunks are still missing.
  int64_t receiving_version() const { return assembler_ ? assembler_->description().version : 0; }
  int missing_chunks() const { return assembler_ ? static_cast<int>(assembler_->Missing().size()) : 0; }
  // Rejections by reason: the auth verdicts ("bad_signature", "wrong_key_role", "replayed",
  // "stale", ...), "malformed", "bad_size", "too_large", "wrong_version", "old_version",
  // "bad_chunk" (hash or size of a chunk), "corrupt" (the whole payload), "timeout".
  const Counters& rejected() const { return rejected_; }
  const Counters& events() const { return events_; }
  // Why the last transfer failed ("" if none did).
  const std::string& last_error() const { return last_error_; }

 private:
  void OnManifest(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void OnChunk(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void Reject(const std::string& reason, const std::string& detail);
  void RequestMissing(int64_t utime);

  lcm::LCM& lcm_;
  channels::MapTransferChannels channels_;
  MapReceiverOptions options_;
  Verifier verifier_;
  lcm::Subscription* manifest_sub_ = nullptr;
  lcm::Subscription* chunk_sub_ = nullptr;
  int64_t have_version_ = 0;
  security::Digest have_sha_{};
  std::optional<fleet::MapAssembler> assembler_;
  int32_t assembler_key_ = 0;
  std::optional<security::Digest> failed_sha_;  // a payload that did not decode: not fetched again
  int64_t now_utime_ = -1;
  int64_t last_progress_utime_ = 0;
  int64_t next_request_utime_ = 0;
  std::optional<ReceivedMap> done_;
  Counters rejected_, events_;
  std::string last_error_;
};

}  // namespace sonarfleet::bridge
