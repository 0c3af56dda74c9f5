#include "core/bridge/map_transfer.h"

#include <algorithm>
#include <sonarfleet/map_request_t.hpp>

#include "core/bridge/decode.h"
#include "core/bridge/map_conversions.h"

namespace sonarfleet::bridge {

MapPublisher::MapPublisher(lcm::LCM& lcm, const channels::MapTransferChannels& channels, Signer* signer,
                           const MapPublisherOptions& options)
    : lcm_(lcm), channels_(channels), signer_(signer), options_(options) {
  subscription_ = lcm_.subscribe(channels_.request, &MapPublisher::OnRequest, this);
}

MapPublisher::~MapPublisher() { lcm_.unsubscribe(subscription_); }

void MapPublisher::Serve(fleet::MapPayload payload) {
  payload_ = std::move(payload);
  queue_.clear();
  queue_head_ = 0;
  queued_.assign(payload_.chunks.size(), 0);
  next_manifest_ = 0;  // announce the new version at once
}

void MapPublisher::OnRequest(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  try {
    auto r = Decode<map_request_t>(rbuf, channel);
    if (!r || r->num_chunk_indices != static_cast<int32_t>(r->chunk_indices.size())) {
      rejected_.Increment("malformed");
      return;
    }
    if (!serving() || (r->map_version != -1 && r->map_version != version())) {
      rejected_.Increment("unknown_map_version");
      return;
    }
    auto want = [&](int32_t i) {
      if (i < 0 || i >= static_cast<int32_t>(payload_.chunks.size())) {
        rejected_.Increment("bad_chunk_index");
        return;
      }
      if (!queued_[i]) {  // asked by several receivers: sent once (everyone hears it)
        queued_[i] = 1;
        queue_.push_back(i);
      }
    };
    if (r->chunk_indices.empty()) {
      for (int32_t i = 0; i < static_cast<int32_t>(payload_.chunks.size()); ++i) want(i);
    } else {
      for (int32_t i : r->chunk_indices) want(i);
    }
  } catch (const std::exception&) {
    rejected_.Increment("exception");
  }
}

void MapPublisher::Tick(int64_t utime) {
  if (!serving() || !signer_) return;
  if (utime >= next_manifest_ || utime < next_manifest_ - static_cast<int64_t>(options_.manifest_period_s * 2e6)) {
    map_manifest_t m = ToLcm(payload_.description, utime);
    signer_->Sign(&m, utime);
    lcm_.publish(channels_.manifest, &m);
    next_manifest_ = utime + static_cast<int64_t>(options_.manifest_period_s * 1e6);
  }
  // Token bucket of max_chunks_per_second, at most one second's worth saved up.
  if (budget_utime_ > 0 && utime > budget_utime_)
    budget_ += (utime - budget_utime_) * 1e-6 * options_.max_chunks_per_second;
  budget_utime_ = utime;
  budget_ = std::min(budget_, static_cast<double>(options_.max_chunks_per_second));
  while (queue_head_ < queue_.size() && budget_ >= 1.0) {
    const int32_t i = queue_[queue_head_++];
    queued_[i] = 0;
    const map_chunk_t c = ChunkToLcm(payload_, i, utime);
    lcm_.publish(channels_.chunk, &c);
    budget_ -= 1.0;
    ++chunks_sent_;
  }
  if (queue_head_ == queue_.size()) {
    queue_.clear();
    queue_head_ = 0;
  }
}

MapReceiver::MapReceiver(lcm::LCM& lcm, const channels::MapTransferChannels& channels, security::Keyring keys,
                         const MapReceiverOptions& options)
    : lcm_(lcm), channels_(channels), options_(options), verifier_(std::move(keys), options.replay) {
  manifest_sub_ = lcm_.subscribe(channels_.manifest, &MapReceiver::OnManifest, this);
  chunk_sub_ = lcm_.subscribe(channels_.chunk, &MapReceiver::OnChunk, this);
}

MapReceiver::~MapReceiver() {
  lcm_.unsubscribe(manifest_sub_);
  lcm_.unsubscribe(chunk_sub_);
}

void MapReceiver::SetHave(int64_t version, const security::Digest& sha256) {
  have_version_ = version;
  have_sha_ = sha256;
  if (assembler_ && assembler_->description().version <= version) assembler_.reset();
}

void MapReceiver::Reject(const std::string& reason, const std::string& detail) {
  rejected_.Increment(reason);
  last_error_ = reason + (detail.empty() ? "" : ": " + detail);
}

void MapReceiver::OnManifest(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  try {
    auto m = Decode<map_manifest_t>(rbuf, channel);
    if (!m || m->num_chunks != static_cast<int32_t>(m->chunk_sha256.size())) {
      Reject("malformed", m ? "chunk hash count does not match num_chunks" : m.error());
      return;
    }
    if (now_utime_ < 0) return;  // no clock yet to judge freshness by; the manifest repeats
    const security::AuthVerdict v = verifier_.Verify(*m, channel, options_.signer_role, now_utime_);
    if (v != security::AuthVerdict::kOk) {
      Reject(security::AuthVerdictCounter(v), "manifest of version " + std::to_string(m->map_version));
      return;
    }
    auto d = FromLcm(*m);
    if (!d) {
      Reject("malformed", d.error());
      return;
    }
    if (d->version == have_version_ && security::DigestsEqual(d->sha256.data(), have_sha_.data())) {
      events_.Increment("repeat");
      return;
    }
    if (d->version <= have_version_) {
      Reject("old_version", "version " + std::to_string(d->version) + " is not above " + std::to_string(have_version_));
      return;
    }
    if (options_.require_next_version && d->version != have_version_ + 1) {
      Reject("wrong_version", "version " + std::to_string(d->version) + " proposed, next is " +
                                  std::to_string(have_version_ + 1));
      return;
    }
    if (d->raw_bytes > options_.max_raw_bytes) {
      Reject("too_large", std::to_string(d->raw_bytes) + " cells, at most " + std::to_string(options_.max_raw_bytes));
      return;
    }
    if (failed_sha_ && security::DigestsEqual(d->sha256.data(), failed_sha_->data())) {
      rejected_.Increment("corrupt");  // known bad: not fetched again
      return;
    }
    if (assembler_ && assembler_->description().version == d->version &&
        security::DigestsEqual(assembler_->description().sha256.data(), d->sha256.data()))
      return;  // being fetched
    auto a = fleet::MapAssembler::Start(*d);
    if (!a) {
      Reject("bad_size", a.error());
      return;
    }
    assembler_ = std::move(*a);
    assembler_key_ = m->auth.key_id;
    last_progress_utime_ = now_utime_;
    next_request_utime_ = now_utime_;  // ask at the next Tick
    events_.Increment("transfers_started");
  } catch (const std::exception& e) {
    Reject("exception", e.what());
  }
}

void MapReceiver::OnChunk(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  try {
    auto c = Decode<map_chunk_t>(rbuf, channel);
    if (!c || c->num_bytes != static_cast<int32_t>(c->data.size()) || c->num_bytes > map_chunk_t::MAX_NUM_BYTES) {
      Reject("malformed", c ? "chunk num_bytes does not match its data" : c.error());
      return;
    }
    if (!assembler_ || c->map_version != assembler_->description().version) return;  // someone else's transfer
    const int32_t expected_chunks = static_cast<int32_t>(assembler_->description().chunk_sha256.size());
    if (c->num_chunks != expected_chunks || !assembler_->Add(c->chunk_index, c->data)) {
      Reject("bad_chunk", "chunk " + std::to_string(c->chunk_index) + " of version " + std::to_string(c->map_version));
      return;
    }
    last_progress_utime_ = now_utime_;
    if (!assembler_->complete()) return;
    auto grid = assembler_->Finish();
    if (!grid) {
      failed_sha_ = assembler_->description().sha256;
      Reject("corrupt", "version " + std::to_string(assembler_->description().version) + ": " + grid.error());
      assembler_.reset();
      return;
    }
    done_ = ReceivedMap{assembler_->Payload(), std::move(*grid), assembler_key_};
    SetHave(done_->payload.description.version, done_->payload.description.sha256);
    events_.Increment("transfers_done");
  } catch (const std::exception& e) {
    Reject("exception", e.what());
  }
}

void MapReceiver::RequestMissing(int64_t utime) {
  map_request_t r{};
  r.utime = utime;
  r.robot_id = options_.requester_id;
  r.map_version = assembler_->description().version;
  r.chunk_indices = assembler_->Missing();
  if (static_cast<int32_t>(r.chunk_indices.size()) > map_request_t::MAX_NUM_CHUNK_INDICES)
    r.chunk_indices.resize(map_request_t::MAX_NUM_CHUNK_INDICES);
  r.num_chunk_indices = static_cast<int32_t>(r.chunk_indices.size());
  lcm_.publish(channels_.request, &r);
  events_.Increment("requests");
}

std::optional<ReceivedMap> MapReceiver::Tick(int64_t utime) {
  // A clock that jumps back (wall time until a simulator's SIM_CLOCK arrives) restarts the schedules.
  if (utime < now_utime_) last_progress_utime_ = next_request_utime_ = utime;
  now_utime_ = utime;
  if (assembler_) {
    if (utime - last_progress_utime_ > static_cast<int64_t>(options_.timeout_s * 1e6)) {
      Reject("timeout", "version " + std::to_string(assembler_->description().version) + ": " +
                            std::to_string(assembler_->Missing().size()) + " chunks never came");
      assembler_.reset();
    } else if (utime >= next_request_utime_) {
      RequestMissing(utime);
      next_request_utime_ = utime + static_cast<int64_t>(options_.request_period_s * 1e6);
    }
  }
  std::optional<ReceivedMap> out = std::move(done_);
  done_.reset();
  return out;
}

}  // namespace sonarfleet::bridge
