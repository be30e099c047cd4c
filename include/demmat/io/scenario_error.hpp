#pragma once
// The error bad scenario input raises: where (file, line, key path) and what was expected.
// Every front end (the command line, Python, a C++ driver) shows the same message.
#include <stdexcept>
#include <string>

namespace demmat::io {

class ScenarioError : public std::runtime_error {
public:
    ScenarioError(const std::string& file, int line, const std::string& key, const std::string& message);
    const std::string& file() const { return file_; }
    int line() const { return line_; }
    const std::string& key() const { return key_; }
    const std::string& message() const { return message_; }  // what was expected, without the place

private:
    std::string file_, key_, message_;
    int line_;
};

}  // namespace demmat::io
