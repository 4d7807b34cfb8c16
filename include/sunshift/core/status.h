// Status: the error type of every sunshift entry point that can fail on input or I/O.
//
// Library functions return a Status (and fill an out-parameter) instead of throwing, in the
// manner of OpenImageIO's ImageBufAlgo. The message is one line that names the file or the
// setting at fault, so the CLI can print it as is. The code maps onto the CLI's exit codes.
#pragma once

#include <string>
#include <utility>

namespace sunshift {

/// What kind of failure a Status reports. The CLI maps these to exit codes (README).
enum class StatusCode {
    ok = 0,            ///< success (exit 0)
    invalid_argument,  ///< a setting or flag is out of range (exit 1, usage error)
    bad_input,         ///< an input file is missing, unreadable, corrupt or too large (exit 2)
    io_error,          ///< an output could not be written (exit 2)
    internal,          ///< a bug or an unexpected library failure (exit 3)
    cancelled,         ///< stopped by a CancelToken (exec.h) before it finished; nothing was produced
};

/// Result of an operation: ok, or a code and a one-line message.
class [[nodiscard]] Status {
public:
    Status() = default;
    Status(StatusCode code, std::string message) : m_code(code), m_message(std::move(message)) {}

    static Status ok() { return {}; }
    static Status invalid_argument(std::string msg) {
        return {StatusCode::invalid_argument, std::move(msg)};
    }
    static Status bad_input(std::string msg) { return {StatusCode::bad_input, std::move(msg)}; }
    static Status io_error(std::string msg) { return {StatusCode::io_error, std::move(msg)}; }
    static Status internal(std::string msg) { return {StatusCode::internal, std::move(msg)}; }
    static Status cancelled(std::string msg) { return {StatusCode::cancelled, std::move(msg)}; }

    bool is_ok() const { return m_code == StatusCode::ok; }
    StatusCode code() const { return m_code; }
    const std::string& message() const { return m_message; }

private:
    StatusCode m_code = StatusCode::ok;
    std::string m_message;
};

/// Short name of a code ("bad input", ...), for messages and tests.
const char* to_string(StatusCode code);

}  // namespace sunshift

/// Return the Status of `expr` from the enclosing function when it is not ok.
#define SUNSHIFT_RETURN_IF_ERROR(expr)               \
    do {                                             \
        ::sunshift::Status sunshift_status_ = (expr); \
        if (!sunshift_status_.is_ok()) return sunshift_status_; \
    } while (0)
