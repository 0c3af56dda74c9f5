#include "fleet-server/node/fleetctl_maps.h"

#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <optional>
#include <sonarfleet/map_manifest_t.hpp>

#include "core/bridge/channels.h"
#include "core/bridge/decode.h"
#include "core/bridge/fleet_clock.h"
#include "core/bridge/map_transfer.h"
#include "core/bridge/map_upload_client.h"
#include "core/bridge/process_support.h"
#include "core/common/flags.h"
#include "core/io/fleet_key_io.h"
#include "core/io/map_io.h"
#include "core/io/map_store.h"

namespace sonarfleet::server {
namespace {

namespace ch = bridge::channels;

constexpr const char* kUsage =
    "usage: fleetctl map upload --key KEYS.yaml --map MAP.yaml [--description TEXT] [--timeout-s S]\n"
    "       fleetctl map download --key KEYS.yaml --out MAP.yaml [--timeout-s S]     (the served version)\n"
    "       fleetctl map download --db FLEET.db --version N --out MAP.yaml [--octomap OUT.bt]\n"
    "       fleetctl map list [--db FLEET.db] [--json]\n";

int Usage(const std::string& problem) {
  std::fprintf(stderr, "fleetctl map: %s\n%s", problem.c_str(), kUsage);
  return 2;
}

std::string Hex(const uint8_t* d, size_t n) {
  static const char* kDigits = "0123456789abcdef";
  std::string s;
  for (size_t i = 0; i < n; ++i) s += std::string{kDigits[d[i] >> 4], kDigits[d[i] & 15]};
  return s;
}

int Upload(Flags& flags) {
  const std::string key_path = flags.String("key", "");
  const std::string map_path = flags.String("map", "");
  const std::string url = flags.String("url", "");
  bridge::UploadOptions options;
  options.timeout_s = flags.Double("timeout-s", options.timeout_s);
  const std::string description = flags.String("description", "fleetctl map upload of " + map_path);
  if (const std::string e = flags.Errors(); !e.empty()) return Usage(e);
  if (key_path.empty() || map_path.empty()) return Usage("upload needs --key and --map");
  auto keys = io::LoadKeyring(key_path);
  auto map = io::LoadRosMap(map_path);
  if (!keys || !map) {
    std::fprintf(stderr, "fleetctl map upload: %s\n", (!keys ? keys.error() : map.error()).c_str());
    return 1;
  }
  lcm::LCM lcm(url);
  if (!lcm.good()) return 1;
  auto done = bridge::UploadToFleetServer(lcm, *keys, &map->grid, description, nullptr, options,
                                          &bridge::InstallStopSignalHandlers());
  if (!done) {
    std::fprintf(stderr, "fleetctl map upload: %s\n", done.error().c_str());
    return 1;
  }
  std::printf("map %s is served as version %lld\n", map_path.c_str(), static_cast<long long>(done->map_version));
  return 0;
}

int DownloadStored(const std::string& db, int64_t version, const std::string& out, const std::string& octomap_out) {
  auto store = io::MapStore::Open(db);
  if (!store) {
    std::fprintf(stderr, "fleetctl map download: %s\n", store.error().c_str());
    return 1;
  }
  auto m = (*store)->Load(version);
  auto grid = m ? fleet::DecodePayload(m->description, m->payload) : Result<grid::OccupancyGrid>::Failure(m.error());
  if (!grid) {
    std::fprintf(stderr, "fleetctl map download: %s\n", grid.error().c_str());
    return 1;
  }
  if (auto s = io::SaveRosMap(*grid, out); !s) {
    std::fprintf(stderr, "fleetctl map download: %s\n", s.error().c_str());
    return 1;
  }
  if (!octomap_out.empty()) {
    auto bt = (*store)->OctomapBt(version);
    std::ofstream f(octomap_out, std::ios::binary | std::ios::trunc);
    if (!bt || !f.write(reinterpret_cast<const char*>(bt->data()), static_cast<std::streamsize>(bt->size()))) {
      std::fprintf(stderr, "fleetctl map download: %s\n", bt ? (octomap_out + ": cannot write").c_str() : bt.error().c_str());
      return 1;
    }
  }
  std::printf("map version %lld written to %s%s%s\n", static_cast<long long>(version), out.c_str(),
              octomap_out.empty() ? "" : " and ", octomap_out.c_str());
  return 0;
}

int Download(Flags& flags) {
  const std::string key_path = flags.String("key", "");
  const std::string out = flags.String("out", "");
  const std::string db = flags.String("db", "");
  const long long version = flags.Int("version", 0);
  const std::string octomap_out = flags.String("octomap", "");
  const std::string url = flags.String("url", "");
  const double timeout_s = flags.Double("timeout-s", 30.0);
  if (const std::string e = flags.Errors(); !e.empty()) return Usage(e);
  if (out.empty()) return Usage("download needs --out MAP.yaml");
  if (!db.empty()) {
    if (version < 1) return Usage("download from --db needs --version N (>= 1; fleetctl map list --db shows them)");
    return DownloadStored(db, version, out, octomap_out);
  }
  if (key_path.empty()) return Usage("download of the served map needs --key KEYS.yaml (to check the server's signature)");
  if (!octomap_out.empty()) return Usage("--octomap needs --db: the OctoMap is stored, not served");
  auto keys = io::LoadKeyring(key_path);
  if (!keys) {
    std::fprintf(stderr, "fleetctl map download: %s\n", keys.error().c_str());
    return 1;
  }
  lcm::LCM lcm(url);
  if (!lcm.good()) return 1;
  bridge::SimOrWallClock clock;
  lcm.subscribe(ch::kSimClock, &bridge::SimOrWallClock::OnClock, &clock);
  bridge::MapReceiver receiver(lcm, ch::kMapDownload, *keys, {});
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    lcm.handleTimeout(20);
    if (auto m = receiver.Tick(clock.Now())) {
      if (auto s = io::SaveRosMap(m->grid, out); !s) {
        std::fprintf(stderr, "fleetctl map download: %s\n", s.error().c_str());
        return 1;
      }
      std::printf("map version %lld (%dx%d cells, %s) written to %s\n",
                  static_cast<long long>(m->payload.description.version), m->grid.geometry().width,
                  m->grid.geometry().height, m->payload.description.description.c_str(), out.c_str());
      return 0;
    }
  }
  std::fprintf(stderr, "fleetctl map download: no verified map within %.0f s%s%s\n", timeout_s,
               receiver.last_error().empty() ? "" : "; last problem: ", receiver.last_error().c_str());
  return 1;
}

int List(Flags& flags) {
  const std::string db = flags.String("db", "");
  const std::string url = flags.String("url", "");
  const double listen_s = flags.Double("listen-s", 1.5);
  const bool json = flags.Bool("json");
  if (const std::string e = flags.Errors(); !e.empty()) return Usage(e);
  lcm::LCM lcm(url);
  if (!lcm.good()) return 1;
  struct Heard {
    std::optional<map_manifest_t> manifest;
    void On(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
      if (auto m = bridge::Decode<map_manifest_t>(rbuf, channel)) manifest = *m;
    }
  } heard;
  lcm.subscribe(ch::kMapManifest, &Heard::On, &heard);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(listen_s);
  while (std::chrono::steady_clock::now() < end) lcm.handleTimeout(20);
  std::vector<io::StoredMapInfo> stored;
  if (!db.empty()) {
    auto store = io::MapStore::Open(db);
    auto list = store ? (*store)->List() : Result<std::vector<io::StoredMapInfo>>::Failure(store.error());
    if (!list) {
      std::fprintf(stderr, "fleetctl map list: %s\n", list.error().c_str());
      return 1;
    }
    stored = std::move(*list);
  }
  const long long served = heard.manifest ? heard.manifest->map_version : 0;
  if (json) {
    std::printf("{\"served_version\": %lld, \"served_sha256\": \"%s\", \"stored\": [", served,
                heard.manifest ? Hex(heard.manifest->sha256, 32).c_str() : "");
    for (size_t i = 0; i < stored.size(); ++i) {
      const auto& v = stored[i];
      std::printf("%s{\"version\": %lld, \"width\": %d, \"height\": %d, \"resolution_m\": %.4f, "
                  "\"compressed_bytes\": %lld, \"octomap_bytes\": %lld, \"stored_utime\": %lld}",
                  i ? ", " : "", static_cast<long long>(v.version), v.width, v.height, v.resolution_m,
                  static_cast<long long>(v.compressed_bytes), static_cast<long long>(v.octomap_bytes),
                  static_cast<long long>(v.stored_utime));
    }
    std::printf("]}\n");
    return 0;
  }
  if (heard.manifest) {
    const auto& m = *heard.manifest;
    std::printf("served: version %lld, %dx%d cells at %.3f m, %lld bytes in %d chunks, sha256 %s..., \"%s\"\n", served,
                m.width, m.height, m.resolution_m, static_cast<long long>(m.compressed_bytes), m.num_chunks,
                Hex(m.sha256, 6).c_str(), m.description.c_str());
  } else {
    std::printf("served: none heard on MAP_MANIFEST within %.1f s\n", listen_s);
  }
  if (db.empty()) return 0;
  std::printf("%-8s %-11s %9s %10s %10s  %s\n", "version", "cells", "res (m)", "payload", "octomap", "source: description");
  for (const auto& v : stored) {
    const std::string cells = std::to_string(v.width) + "x" + std::to_string(v.height);
    std::printf("%-8lld %-11s %9.3f %8lld B %8lld B  %s: %s\n", static_cast<long long>(v.version), cells.c_str(),
                v.resolution_m, static_cast<long long>(v.compressed_bytes), static_cast<long long>(v.octomap_bytes),
                v.source.c_str(), v.description.c_str());
  }
  if (stored.empty()) std::printf("(no map stored in %s)\n", db.c_str());
  return 0;
}

}  // namespace

int FleetctlMap(int argc, char** argv) {
  if (argc < 2) return Usage("say upload, download or list");
  const std::string verb = argv[1];
  if (verb == "--help" || verb == "-h") {
    std::printf("%s", kUsage);
    return 0;
  }
  Flags flags(argc - 1, argv + 1, {"json"});
  if (verb == "upload") return Upload(flags);
  if (verb == "download") return Download(flags);
  if (verb == "list") return List(flags);
  return Usage("unknown map command '" + verb + "'");
}

}  // namespace sonarfleet::server
