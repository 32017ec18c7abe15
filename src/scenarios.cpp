// The scenario layer compiled once for tfc's own programs (include/tfc/io/run.hpp): every
// kind's run, its engines and its writers, in one unit, where four units of their own had
// compiled their shared parts four times.
#define TFC_INSTANTIATE_SCENARIOS
#include <tfc/io/run.hpp>
