#pragma once
/// \file
/// The two SUNDIALS generations tfc builds with, behind one interface: 6 (Debian
/// bookworm) and 7 (Debian trixie). They differ in the context's communicator
/// argument and in error handling (7 replaced CVodeSetErrHandlerFn by the context's
/// handler stack).

#include <cvode/cvode.h>
#include <sundials/sundials_config.h>
#include <sundials/sundials_context.h>

namespace tfc::sim::sundials {

/// Receives CVODE's error messages: the function that failed and its message.
using ErrorSink = void (*)(const char* function, const char* message, void* data) noexcept;

#if SUNDIALS_VERSION_MAJOR >= 7
inline int create_context(SUNContext* ctx) { return SUNContext_Create(SUN_COMM_NULL, ctx); }

namespace detail {
struct SinkData {
  ErrorSink sink;
  void* data;
};
inline void forward(int, const char* function, const char*, const char* message, SUNErrCode, void* data,
                    SUNContext) {
  auto* d = static_cast<SinkData*>(data);
  d->sink(function, message, d->data);
}
}  // namespace detail

/// Routes the errors of CVODE memory `mem` on context `ctx` to `sink` (in place of the
/// default handler, which prints to stderr). `storage` outlives the solver.
inline void set_error_sink(SUNContext ctx, void* /*mem*/, ErrorSink sink, void* data, detail::SinkData& storage) {
  storage = {sink, data};
  SUNContext_ClearErrHandlers(ctx);
  SUNContext_PushErrHandler(ctx, &detail::forward, &storage);
}
#else
inline int create_context(SUNContext* ctx) { return SUNContext_Create(nullptr, ctx); }

namespace detail {
struct SinkData {
  ErrorSink sink;
  void* data;
};
inline void forward(int, const char*, const char* function, char* message, void* data) {
  auto* d = static_cast<SinkData*>(data);
  d->sink(function, message, d->data);
}
}  // namespace detail

inline void set_error_sink(SUNContext /*ctx*/, void* mem, ErrorSink sink, void* data, detail::SinkData& storage) {
  storage = {sink, data};
  CVodeSetErrHandlerFn(mem, &detail::forward, &storage);
}
#endif

}  // namespace tfc::sim::sundials
