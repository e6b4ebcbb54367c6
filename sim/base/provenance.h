// What made a result, for the pages that show one: the source it was built
// from, the machine and the time.
#pragma once

#include <string>

namespace relnav {

// `git describe` of the source at build time: "1a2b3c4d5e6f", with "-dirty"
// when it held uncommitted changes; "unknown" outside a git checkout.
const char* relnav_commit();
// "2 cores, AMD EPYC 7B13" (/proc/cpuinfo's model name; "unknown CPU" without it).
std::string machine_summary();
// The time now, UTC: "2026-12-23 15:54 UTC".
std::string utc_now_text();

}  // namespace relnav
