#pragma once
// Runs a blocking function (store access, admin work) on the worker pool
// and resumes the calling coroutine on its own executor with the result:
// the I/O thread never blocks on disk.

#include <optional>
#include <type_traits>
#include <utility>

#include <boost/asio/awaitable.hpp>
#include <boost/asio/co_spawn.hpp>
#include <boost/asio/use_awaitable.hpp>

namespace vlp::server {

template <typename Executor, typename Function>
boost::asio::awaitable<std::invoke_result_t<Function>> run_on(Executor executor, Function function) {
  using Result = std::invoke_result_t<Function>;
  // co_spawn's completion needs a default-constructible value; optional is one.
  std::optional<Result> result = co_await boost::asio::co_spawn(
      executor,
      [function = std::move(function)]() mutable -> boost::asio::awaitable<std::optional<Result>> {
        co_return std::optional<Result>(function());
      },
      boost::asio::use_awaitable);
  co_return std::move(*result);
}

}  // namespace vlp::server
