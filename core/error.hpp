// hemoscale — core/error.hpp
/// \file
/// \brief User-facing errors. Every bad input ends as one of these: a one-line reason, never a crash.
#pragma once
#include <stdexcept>
#include <string>

namespace hemoscale {

/// An error the user can act on: the message says what is wrong, the bound, and how to fix it.
class Error : public std::runtime_error {
public:
    explicit Error(const std::string& what) : std::runtime_error(what) {}
};

/// Where a deck value came from: file and 1-based line (0 when set on the command line).
struct Location {
    std::string file;
    int line = 0;
    std::string str() const
    {
        if (file.empty()) return "<deck>";
        return line > 0 ? file + ":" + std::to_string(line) : file;
    }
};

/// An error in an input deck, formatted "file:line: key 'a.b': message".
class DeckError : public Error {
public:
    DeckError(const Location& where, const std::string& key, const std::string& message)
        : Error(where.str() + ": " + (key.empty() ? std::string() : "key '" + key + "': ") + message),
          where_(where), key_(key) {}
    const Location& where() const { return where_; }
    const std::string& key() const { return key_; }

private:
    Location where_;
    std::string key_;
};

} // namespace hemoscale
