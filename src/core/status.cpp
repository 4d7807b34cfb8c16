// Names of status codes.
#include <sunshift/core/status.h>

namespace sunshift {

const char* to_string(StatusCode code) {
    switch (code) {
        case StatusCode::ok: return "ok";
        case StatusCode::invalid_argument: return "invalid argument";
        case StatusCode::bad_input: return "bad input";
        case StatusCode::io_error: return "I/O error";
        case StatusCode::internal: return "internal error";
        case StatusCode::cancelled: return "cancelled";
    }
    return "unknown";
}

}  // namespace sunshift
