// Fork-join over a fixed number of workers that survives the OS refusing threads.
#pragma once

#include <functional>
#include <thread>

namespace voxplore {

/// Starts a thread running `body`; std::system_error when the OS refuses (the default is
/// std::thread's constructor). Replaceable so that tests can refuse threads on purpose.
using ThreadStarter = std::function<std::thread(std::function<void()> body)>;

/// Runs work(w) for every w in [0, workers): w = 1 .. workers - 1 on threads of their own,
/// w = 0 on the calling thread. A worker whose thread the OS refuses (std::system_error) is
/// run by the calling thread after its own share: the result is the same, only slower, and
/// no thread is left unjoined. The first exception of a worker (by index) is rethrown after
/// every worker has finished.
void runWorkers(int workers, const std::function<void(int worker)>& work, const ThreadStarter& start = {});

}  // namespace voxplore
