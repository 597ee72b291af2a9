// run_lock.hpp: one process per run folder (docs/reliability.md 2).  An exclusive flock(2) on
// RUN/run.lock, taken before anything in the folder is written or truncated and held until the
// process ends.  The kernel drops it however the process ends (kill -9 included; on node loss
// the file server's lock recovery does), so a stale lock never blocks a resume.  The file keeps
// the holder's pid and host for the message a second process gets; it stays in the folder.
#pragma once

#include "engine/model/error.hpp"

#include <string>

namespace io {

inline constexpr const char* run_lock_name = "run.lock";
inline constexpr int run_folder_busy_status = 73;   // EX_CANTCREAT: the folder has another owner

// The folder is held by another process; the message names the folder, pid and host.
struct RunFolderBusy : model::Error {
    using model::Error::Error;
};

class RunFolderLock {
public:
    // Creates `dir` if needed and takes its lock; throws RunFolderBusy when another process holds
    // it, model::Error when the lock file cannot be made.
    explicit RunFolderLock(const std::string& dir);
    ~RunFolderLock();
    RunFolderLock(const RunFolderLock&) = delete;
    RunFolderLock& operator=(const RunFolderLock&) = delete;

private:
    int fd_ = -1;
};

}  // namespace io
