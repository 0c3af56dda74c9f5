#include "tools/load/proc_stats.h"

#include <dirent.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>

namespace sonarfleet::tools {
namespace {

std::string Slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace

Result<double> ReadCpuSeconds(int pid) {
  const std::string path = "/proc/" + std::to_string(pid) + "/stat";
  const std::string text = Slurp(path);
  // The command name (field 2) is in parentheses and may hold spaces: count after the last ')'.
  const size_t close = text.rfind(')');
  if (close == std::string::npos) return Result<double>::Failure(path + ": unreadable");
  std::istringstream in(text.substr(close + 1));
  std::string field;
  unsigned long long utime = 0, stime = 0;
  // Fields 3.. : state ppid pgrp session tty tpgid flags minflt cminflt majflt cmajflt utime stime
  for (int i = 3; i <= 15 && (in >> field); ++i) {
    if (i == 14) utime = std::stoull(field);
    if (i == 15) stime = std::stoull(field);
  }
  if (!in) return Result<double>::Failure(path + ": too few fields");
  return static_cast<double>(utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

Result<double> ReadRunDelaySeconds(int pid) {
  const std::string dir = "/proc/" + std::to_string(pid) + "/task";
  DIR* d = opendir(dir.c_str());
  if (!d) return Result<double>::Failure(dir + ": unreadable");
  double total = 0;
  while (dirent* e = readdir(d)) {
    if (e->d_name[0] == '.') continue;
    std::istringstream in(Slurp(dir + "/" + e->d_name + "/schedstat"));
    unsigned long long run_ns = 0, wait_ns = 0;
    if (in >> run_ns >> wait_ns) total += wait_ns * 1e-9;
  }
  closedir(d);
  return total;
}

Result<double> ReadMemoryMb(int pid, const std::string& key) {
  const std::string path = "/proc/" + std::to_string(pid) + "/status";
  std::istringstream in(Slurp(path));
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key + ":", 0) != 0) continue;
    std::istringstream v(line.substr(key.size() + 1));
    double kb = 0;
    if (v >> kb) return kb * 1024.0 / 1e6;
  }
  return Result<double>::Failure(path + ": no " + key);
}

std::set<uint64_t> SocketInodes(int pid) {
  std::set<uint64_t> out;
  const std::string dir = "/proc/" + std::to_string(pid) + "/fd";
  DIR* d = opendir(dir.c_str());
  if (!d) return out;
  while (dirent* e = readdir(d)) {
    char target[256];
    const std::string link = dir + "/" + e->d_name;
    const ssize_t n = readlink(link.c_str(), target, sizeof(target) - 1);
    if (n <= 0) continue;
    target[n] = '\0';
    unsigned long long inode = 0;
    if (std::sscanf(target, "socket:[%llu]", &inode) == 1) out.insert(inode);
  }
  closedir(d);
  return out;
}

UdpSocketStats ParseProcNetUdp(const std::string& table, const std::set<uint64_t>& inodes) {
  // sl local_address rem_address st tx_queue:rx_queue tr:tm->when retrnsmt uid timeout inode ref pointer drops
  UdpSocketStats s;
  std::istringstream in(table);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::string sl, local, remote, st, queues, timer, retr, uid, timeout, ref, pointer;
    unsigned long long inode = 0;
    long long drops = 0;
    if (!(row >> sl >> local >> remote >> st >> queues >> timer >> retr >> uid >> timeout >> inode >> ref >> pointer >>
          drops))
      continue;  // the header, or a row we do not understand
    if (!inodes.count(inode)) continue;
    const size_t colon = queues.find(':');
    if (colon == std::string::npos) continue;
    ++s.sockets;
    s.rx_queue_bytes += std::stoll(queues.substr(colon + 1), nullptr, 16);
    s.drops += drops;
  }
  return s;
}

UdpSocketStats ReadUdpStats(int pid) {
  const std::set<uint64_t> inodes = SocketInodes(pid);
  UdpSocketStats a = ParseProcNetUdp(Slurp("/proc/net/udp"), inodes);
  const UdpSocketStats b = ParseProcNetUdp(Slurp("/proc/net/udp6"), inodes);
  a.sockets += b.sockets;
  a.rx_queue_bytes += b.rx_queue_bytes;
  a.drops += b.drops;
  return a;
}

}  // namespace sonarfleet::tools
