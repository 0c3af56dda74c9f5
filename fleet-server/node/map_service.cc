#include "fleet-server/node/map_service.h"

#include <cstdio>

#include "core/bridge/calibration_conversions.h"
#include "core/bridge/channels.h"
#include "core/bridge/decode.h"

namespace sonarfleet::server {

namespace ch = bridge::channels;

namespace {

bridge::MapReceiverOptions UploadOptions(bridge::MapReceiverOptions o) {
  o.signer_role = security::KeyRole::kRig;
  o.require_next_version = true;
  o.requester_id = "";
  return o;
}

}  // namespace

MapService::MapService(lcm::LCM& lcm, bridge::Signer* signer, const MapServiceOptions& options)
    : options_(options),
      publisher_(lcm, ch::kMapDownload, signer, {options.manifest_period_s, options.max_chunks_per_second}),
      uploads_(lcm, ch::kMapUpload, options.upload_keys, UploadOptions(options.upload)) {
  if (!options_.store) return;
  auto newest = options_.store->Newest();
  if (!newest) {
    std::fprintf(stderr, "fleet-server: %s\n", newest.error().c_str());
    rejected_.Increment("store_error");
    return;
  }
  if (!*newest) return;
  const io::StoredMap& m = **newest;
  auto grid = fleet::DecodePayload(m.description, m.payload);
  if (!grid) {
    std::fprintf(stderr, "fleet-server: %s: stored map version %lld: %s\n", options_.store->path().c_str(),
                 static_cast<long long>(m.description.version), grid.error().c_str());
    rejected_.Increment("store_error");
    return;
  }
  grid_ = std::move(*grid);
  publisher_.Serve(fleet::PayloadFromCompressed(m.description, m.payload, options_.chunk_bytes));
  uploads_.SetHave(version(), description().sha256);
}

bool MapService::SetMap(const grid::OccupancyGrid& map, int64_t version, const std::string& description,
                        const std::string& source) {
  if (version < 1 || version <= this->version()) return false;
  return Serve(fleet::EncodeMap(map, version, description, options_.chunk_bytes), map, source, now_utime_);
}

bool MapService::Serve(fleet::MapPayload payload, grid::OccupancyGrid grid, const std::string& source,
                       int64_t utime) {
  if (options_.store) {
    if (auto s = options_.store->SaveMap(payload.description, fleet::JoinChunks(payload), source, utime); !s) {
      std::fprintf(stderr, "fleet-server: %s\n", s.error().c_str());
      rejected_.Increment("store_error");
      uploads_.SetHave(version(), description().sha256);  // the current map stays
      return false;
    }
  }
  publisher_.Serve(std::move(payload));
  grid_ = std::move(grid);
  uploads_.SetHave(version(), description().sha256);
  return true;
}

void MapService::Tick(int64_t utime) {
  now_utime_ = utime;
  if (auto m = uploads_.Tick(utime)) {
    const int64_t v = m->payload.description.version;
    fleet::MapPayload served =
        fleet::PayloadFromCompressed(m->payload.description, fleet::JoinChunks(m->payload), options_.chunk_bytes);
    if (Serve(std::move(served), std::move(m->grid), "upload signed by key " + std::to_string(m->key_id), utime)) {
      events_.Increment("uploads_accepted");
      std::fprintf(stderr, "fleet-server: map version %lld accepted from key %d (%dx%d cells), served from now on\n",
                   static_cast<long long>(v), m->key_id, grid_->geometry().width, grid_->geometry().height);
    } else {
      rejected_.Increment("upload_store_error");
    }
  }
  if (uploads_.rejected().Total() != upload_rejections_seen_) {
    upload_rejections_seen_ = uploads_.rejected().Total();
    std::fprintf(stderr, "fleet-server: map upload rejected: %s; current map version %lld stays\n",
                 uploads_.last_error().c_str(), static_cast<long long>(version()));
  }
  publisher_.Tick(utime);
}

Counters MapService::rejected() const {
  Counters all = rejected_;
  for (const auto& [name, n] : publisher_.rejected().all()) all.Increment(name, n);
  for (const auto& [name, n] : uploads_.rejected().all()) all.Increment("upload_" + name, n);
  return all;
}

CalibrationService::CalibrationService(lcm::LCM& lcm, bridge::Signer* signer,
                                       const CalibrationServiceOptions& options)
    : lcm_(lcm), signer_(signer), options_(options), verifier_(options.upload_keys, options.replay) {
  subscription_ = lcm_.subscribe(ch::kCalibrationUpload, &CalibrationService::OnUpload, this);
  if (!options_.store) return;
  auto stored = options_.store->LatestCalibrations();
  if (!stored) {
    std::fprintf(stderr, "fleet-server: %s\n", stored.error().c_str());
    rejected_.Increment("store_error");
    return;
  }
  for (const io::StoredCalibration& c : *stored) {
    calibration_t m;
    if (m.decode(c.message.data(), 0, static_cast<int>(c.message.size())) < 0 || !bridge::FromLcm(m)) {
      std::fprintf(stderr, "fleet-server: %s: stored calibration of %s does not decode\n",
                   options_.store->path().c_str(), c.robot_id.c_str());
      rejected_.Increment("store_error");
      continue;
    }
    served_[m.robot_id] = m;
  }
}

CalibrationService::~CalibrationService() { lcm_.unsubscribe(subscription_); }

const calibration_t* CalibrationService::Find(const std::string& robot_id) const {
  auto it = served_.find(robot_id);
  return it == served_.end() ? nullptr : &it->second;
}

void CalibrationService::OnUpload(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  try {
    auto m = bridge::Decode<calibration_t>(rbuf, channel);
    if (!m) {
      rejected_.Increment("malformed");
      return;
    }
    if (now_utime_ < 0) return;  // no clock yet; the rig repeats
    if (const auto v = verifier_.Verify(*m, channel, security::KeyRole::kRig, now_utime_);
        v != security::AuthVerdict::kOk) {
      rejected_.Increment(security::AuthVerdictCounter(v));
      return;
    }
    auto record = bridge::FromLcm(*m);
    if (!record) {
      rejected_.Increment("malformed");
      std::fprintf(stderr, "fleet-server: calibration upload rejected: %s\n", record.error().c_str());
      return;
    }
    if (!ch::IsValidRobotId(m->robot_id)) {
      rejected_.Increment("bad_robot_id");
      return;
    }
    if (const calibration_t* current = Find(m->robot_id)) {
      if (current->calibrated_utime == m->calibrated_utime) return;  // a repeat
      if (current->calibrated_utime > m->calibrated_utime) {
        rejected_.Increment("old_calibration");
        return;
      }
    }
    if (options_.store) {
      std::vector<uint8_t> bytes(m->getEncodedSize());
      m->encode(bytes.data(), 0, static_cast<int>(bytes.size()));
      if (auto s = options_.store->SaveCalibration({m->robot_id, m->calibrated_utime, now_utime_, bytes}); !s) {
        std::fprintf(stderr, "fleet-server: %s\n", s.error().c_str());
        rejected_.Increment("store_error");
        return;
      }
    }
    served_[m->robot_id] = *m;
    events_.Increment("calibrations_accepted");
    next_publish_ = 0;  // serve it at once
    std::fprintf(stderr, "fleet-server: calibration of %s (calibrated_utime %lld) accepted\n", m->robot_id.c_str(),
                 static_cast<long long>(m->calibrated_utime));
  } catch (const std::exception& e) {
    rejected_.Increment("exception");
  }
}

void CalibrationService::Tick(int64_t utime) {
  if (utime < now_utime_) next_publish_ = utime;  // the clock went back (wall -> sim)
  now_utime_ = utime;
  if (!signer_ || utime < next_publish_) return;
  for (const auto& [id, c] : served_) {
    calibration_t out = c;
    out.utime = utime;
    signer_->Sign(&out, utime);
    lcm_.publish(ch::Calibration(id), &out);
  }
  next_publish_ = utime + static_cast<int64_t>(options_.period_s * 1e6);
}

}  // namespace sonarfleet::server
