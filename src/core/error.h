// Two tiers of errors (STYLE.md): InputError for bad user input or bad data, carrying the
// file and the field that is wrong; VVIS_CHECK for internal invariants.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace vvis {

// A user or data error. The message reads "FILE: FIELD: what was expected, got what".
// The CLI prints it and exits with status 2.
class InputError : public std::runtime_error {
  public:
    InputError(const std::string& file, const std::string& field, const std::string& message)
        : std::runtime_error(compose(file, field, message)), file_(file), field_(field) {}

    const std::string& file() const { return file_; }
    const std::string& field() const { return field_; }

  private:
    static std::string compose(const std::string& file, const std::string& field,
                               const std::string& message) {
        std::string s = file.empty() ? std::string("<input>") : file;
        if (!field.empty()) s += ": " + field;
        return s + ": " + message;
    }
    std::string file_;
    std::string field_;
};

// An internal invariant was broken; the CLI exits with status 1.
class InternalError : public std::logic_error {
  public:
    using std::logic_error::logic_error;
};

}  // namespace vvis

#define VVIS_CHECK(cond)                                                                         \
    do {                                                                                         \
        if (!(cond))                                                                             \
            throw ::vvis::InternalError(std::string(__FILE__) + ":" + std::to_string(__LINE__) + \
                                        ": check failed: " #cond);                               \
    } while (0)

#define VVIS_CHECK_EQ(a, b)                                                                 \
    do {                                                                                    \
        const auto& vvis_a_ = (a);                                                          \
        const auto& vvis_b_ = (b);                                                          \
        if (!(vvis_a_ == vvis_b_)) {                                                        \
            std::ostringstream vvis_os_;                                                    \
            vvis_os_ << __FILE__ << ":" << __LINE__ << ": check failed: " #a " == " #b " (" \
                     << vvis_a_ << " vs " << vvis_b_ << ")";                                \
            throw ::vvis::InternalError(vvis_os_.str());                                    \
        }                                                                                   \
    } while (0)
