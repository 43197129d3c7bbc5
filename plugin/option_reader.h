// Reading gtri options and hints from an ImageSpec, shared by the writer's
// options (writer_options.h) and the reader's hints (reader_hints.h): a
// value is accepted whatever type oiiotool or an application gave it, and a
// wrong one is refused with a message that names it and its valid range.
#pragma once
#include <OpenImageIO/imageio.h>

#include <initializer_list>
#include <string>

namespace gtri_plugin {

// A number written in full: "0.25", " 3 ", "1e3"; not "", "abc", "2x", "nan".
bool parse_number(const std::string& text, double& value);

// The attribute as a number, whatever type oiiotool or an application gave
// it (--attrib makes ints, floats or strings from the text). False if it is
// none of these or does not read as a finite number.
bool number_of(const OIIO::ParamValue& p, double& value);

// The attribute's text: a string as it is, a number in its usual form.
std::string text_of(const OIIO::ParamValue& p);

struct OptionReader {
    const OIIO::ImageSpec& spec;
    std::string& error;

    const OIIO::ParamValue* find(const char* name) const { return spec.find_attribute(name); }
    bool fail(std::string message);  // error = "gtri: " + message; false
    // A number in [lo, hi] (integer if `integral`); absent: `value` stays.
    bool number(const char* name, double lo, double hi, bool integral, double& value, const char* range);
    // One of `choices` (any case; numbers as their text); absent: `value` stays.
    bool choice(const char* name, std::initializer_list<const char*> choices, std::string& value, const char* what);
    bool on_off(const char* name, bool& value);
};

}  // namespace gtri_plugin
