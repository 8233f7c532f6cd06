#include "voxplore/core/parallel.hpp"

#include <exception>
#include <system_error>
#include <vector>

namespace voxplore {

void runWorkers(int workers, const std::function<void(int worker)>& work, const ThreadStarter& start) {
  if (workers <= 1) {
    if (workers == 1) work(0);
    return;
  }
  const auto n = static_cast<std::size_t>(workers);
  std::vector<std::exception_ptr> errors(n);
  auto guarded = [&](int w) {
    try {
      work(w);
    } catch (...) {
      errors[static_cast<std::size_t>(w)] = std::current_exception();
    }
  };
  std::vector<std::thread> threads;
  std::vector<int> refused;
  threads.reserve(n - 1);
  for (int w = 1; w < workers; ++w) {
    try {
      std::function<void()> body = [&guarded, w] { guarded(w); };
      threads.push_back(start ? start(std::move(body)) : std::thread(std::move(body)));
    } catch (const std::system_error&) {
      refused.push_back(w);
    } catch (const std::bad_alloc&) {
      refused.push_back(w);
    }
  }
  guarded(0);
  for (const int w : refused) guarded(w);
  for (std::thread& t : threads) t.join();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace voxplore
