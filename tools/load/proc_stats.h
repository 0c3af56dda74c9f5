#pragma once
// What /proc says about a process: CPU time, memory, and its UDP sockets' receive queue
// and kernel drop counter (a datagram dropped there was never seen by the process). Read in
// the process's own network namespace (/proc/net/udp lists that namespace's sockets).
#include <cstdint>
#include <set>
#include <string>

#include "core/common/result.h"

namespace sonarfleet::tools {

struct UdpSocketStats {
  int sockets = 0;
  int64_t rx_queue_bytes = 0;  // summed over the sockets
  int64_t drops = 0;           // summed over the sockets
};

// utime + stime of /proc/PID/stat in seconds.
Result<double> ReadCpuSeconds(int pid);
// Seconds the process's threads spent runnable but waiting for a CPU (field 2 of
// /proc/PID/task/*/schedstat, summed): a process pinned to a core shared with other work
// falls behind by this much, whatever its own efficiency.
Result<double> ReadRunDelaySeconds(int pid);
// VmRSS ("VmRSS") or peak (key "VmHWM") of /proc/PID/status in MB (1e6 bytes).
Result<double> ReadMemoryMb(int pid, const std::string& key = "VmRSS");
// Inodes of the sockets PID has open (/proc/PID/fd -> "socket:[INODE]").
std::set<uint64_t> SocketInodes(int pid);
// Sums the rows of a /proc/net/udp (or udp6) table whose inode is in `inodes`.
// Rows that do not parse are skipped.
UdpSocketStats ParseProcNetUdp(const std::string& table, const std::set<uint64_t>& inodes);
// ParseProcNetUdp over /proc/net/udp and /proc/net/udp6 for PID's sockets.
UdpSocketStats ReadUdpStats(int pid);

}  // namespace sonarfleet::tools
