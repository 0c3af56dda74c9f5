#include "core/bridge/map_upload_client.h"

#include <chrono>
#include <cstdio>
#include <sonarfleet/calibration_t.hpp>
#include <sonarfleet/map_manifest_t.hpp>

#include "core/bridge/auth.h"
#include "core/bridge/calibration_conversions.h"
#include "core/bridge/channels.h"
#include "core/bridge/decode.h"
#include "core/bridge/fleet_clock.h"
#include "core/bridge/map_transfer.h"
#include "core/bridge/process_support.h"

namespace sonarfleet::bridge {
namespace {

namespace ch = channels;

// What the uploader hears from the server (and the fleet's clock).
struct Acks : SimOrWallClock {
  const security::Keyring* keys = nullptr;
  bool check_server = false;
  std::optional<map_manifest_t> manifest;  // the newest genuine MAP_MANIFEST
  int64_t calibrated_utime = 0;            // newest on CALIBRATION_<robot>
  template <typename Msg>
  bool Genuine(const Msg& msg) const {
    return !check_server || CheckSignature(msg, *keys, security::KeyRole::kServer) == security::AuthVerdict::kOk;
  }
  void OnManifest(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    auto m = Decode<map_manifest_t>(rbuf, channel);
    if (m && Genuine(*m) && (!manifest || m->map_version >= manifest->map_version)) manifest = *m;
  }
  void OnCalibration(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    auto c = Decode<calibration_t>(rbuf, channel);
    if (c && Genuine(*c)) calibrated_utime = std::max(calibrated_utime, c->calibrated_utime);
  }
};

}  // namespace

Result<UploadOutcome> UploadToFleetServer(lcm::LCM& lcm, const security::Keyring& keys,
                                          const grid::OccupancyGrid* map, const std::string& description,
                                          const io::RobotCalibrationRecord* calibration,
                                          const UploadOptions& options, const std::atomic<bool>* stop) {
  using R = Result<UploadOutcome>;
  const security::FleetKey* rig_key = keys.FirstWithRole(security::KeyRole::kRig);
  if (!rig_key) return R::Failure("no key with role rig to sign the upload");
  if (calibration && !ch::IsValidRobotId(calibration->robot_id))
    return R::Failure("calibration robot_id '" + calibration->robot_id + "' is not a valid robot id");
  Acks acks;
  acks.keys = &keys;
  acks.check_server = keys.FirstWithRole(security::KeyRole::kServer) != nullptr;
  std::vector<lcm::Subscription*> subs = {lcm.subscribe(ch::kSimClock, &SimOrWallClock::OnClock, static_cast<SimOrWallClock*>(&acks)),
                                          lcm.subscribe(ch::kMapManifest, &Acks::OnManifest, &acks)};
  if (calibration) subs.push_back(lcm.subscribe(ch::Calibration(calibration->robot_id), &Acks::OnCalibration, &acks));
  struct Unsubscribe {
    lcm::LCM& lcm;
    std::vector<lcm::Subscription*>& subs;
    ~Unsubscribe() {
      for (auto* s : subs) lcm.unsubscribe(s);
    }
  } unsubscribe{lcm, subs};

  const auto start = std::chrono::steady_clock::now();
  auto elapsed_s = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  auto stopped = [&] { return stop && stop->load(); };
  while (elapsed_s() < options.listen_s && !stopped()) lcm.handleTimeout(20);

  Signer signer(*rig_key, WallUtime());
  MapPublisher publisher(lcm, ch::kMapUpload, &signer, {1.0, options.max_chunks_per_second});
  UploadOutcome out;
  auto propose = [&](int64_t version) {
    publisher.Serve(fleet::EncodeMap(*map, version, description, options.chunk_bytes));
    out.map_version = version;
  };
  if (map) propose(acks.manifest ? acks.manifest->map_version + 1 : 1);
  std::optional<calibration_t> cal_msg;
  if (calibration) cal_msg = ToLcm(*calibration, 0);
  int64_t next_calibration = 0;
  auto map_done = [&] {
    return !map || (acks.manifest && acks.manifest->map_version == out.map_version &&
                    security::DigestsEqual(acks.manifest->sha256, publisher.payload().description.sha256.data()));
  };
  auto calibration_done = [&] { return !calibration || acks.calibrated_utime >= calibration->calibrated_utime; };
  while (!(map_done() && calibration_done())) {
    if (stopped()) return R::Failure("stopped");
    if (elapsed_s() > options.listen_s + options.timeout_s) {
      std::string what;
      if (!map_done())
        what = "MAP_MANIFEST never showed version " + std::to_string(out.map_version) + " with this map's SHA-256" +
               (acks.manifest ? " (it serves version " + std::to_string(acks.manifest->map_version) + ")"
                              : " (no manifest heard)");
      if (!calibration_done())
        what += std::string(what.empty() ? "" : "; ") + "CALIBRATION_" + calibration->robot_id +
                " never showed calibrated_utime " + std::to_string(calibration->calibrated_utime);
      return R::Failure(what + " within " + std::to_string(static_cast<int>(options.timeout_s)) +
                        " s; the server's log says why it refused");
    }
    lcm.handleTimeout(10);
    const int64_t now = acks.Now();
    // Another map was accepted as our version meanwhile: propose the next one.
    if (map && acks.manifest && acks.manifest->map_version >= out.map_version && !map_done()) {
      std::fprintf(stderr, "upload: the server took another map as version %lld; proposing version %lld\n",
                   static_cast<long long>(acks.manifest->map_version),
                   static_cast<long long>(acks.manifest->map_version + 1));
      propose(acks.manifest->map_version + 1);
    }
    if (map && !map_done()) publisher.Tick(now);
    if (cal_msg && !calibration_done() && (now >= next_calibration || now < next_calibration - 2'000'000)) {
      cal_msg->utime = now;
      signer.Sign(&*cal_msg, now);
      lcm.publish(ch::kCalibrationUpload, &*cal_msg);
      next_calibration = now + static_cast<int64_t>(options.calibration_period_s * 1e6);
    }
  }
  out.calibrated_utime = calibration ? calibration->calibrated_utime : 0;
  out.chunks_sent = publisher.chunks_sent();
  out.seconds = elapsed_s();
  if (!map) out.map_version = 0;
  return out;
}

}  // namespace sonarfleet::bridge
