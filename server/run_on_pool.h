#pragma once
// Runs a blocking function (store access, admin work) on the worker pool
// and resumes the calling coroutine on its own executor with the result:
// the I/O thread never blocks on disk.
//
// Written with async_initiate rather than a coroutine lambda: a lambda
// coroutine's captures live in the closure, not in the coroutine frame, and
// would be gone by the time the pool runs it. Both arguments are taken by
// reference: GCC 12 destroys non-trivial temporaries of a co_await operand
// twice, so callers pass a named pool and a named function.

#include <optional>
#include <type_traits>
#include <utility>

#include <boost/asio/associated_executor.hpp>
#include <boost/asio/async_result.hpp>
#include <boost/asio/awaitable.hpp>
#include <boost/asio/dispatch.hpp>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/thread_pool.hpp>
#include <boost/asio/use_awaitable.hpp>

namespace vlp::server {

template <typename Function>
boost::asio::awaitable<std::invoke_result_t<Function>> run_on(boost::asio::thread_pool& pool, const Function& function) {
  using Result = std::invoke_result_t<Function>;
  std::optional<Result> result = co_await boost::asio::async_initiate<decltype(boost::asio::use_awaitable),
                                                                      void(std::optional<Result>)>(
      [&pool](auto handler, Function f) {
        auto work = boost::asio::make_work_guard(boost::asio::get_associated_executor(handler));
        boost::asio::post(pool, [handler = std::move(handler), f = std::move(f), work = std::move(work)]() mutable {
          std::optional<Result> value(f());
          auto home = work.get_executor();
          boost::asio::dispatch(home, [handler = std::move(handler), value = std::move(value)]() mutable {
            std::move(handler)(std::move(value));
          });
        });
      },
      boost::asio::use_awaitable, function);
  co_return std::move(*result);
}

}  // namespace vlp::server
