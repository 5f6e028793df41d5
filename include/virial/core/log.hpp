// Logging: rank 0 writes to stdout; errors go to stderr. A line is flushed at once so
// that a log read during the run (or after a crash) is complete.
#pragma once
#include <string>

namespace virial {

class Communicator;

namespace log {
void set_communicator(const Communicator* comm);  // before it is set, every rank prints
void info(const std::string& line);               // rank 0 only, stdout
void warning(const std::string& line);            // rank 0 only, stdout, "warning: " prefix
void error(const std::string& line);              // the calling rank, stderr
}  // namespace log

// printf-style formatting into a std::string.
std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

}  // namespace virial
