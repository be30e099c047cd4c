#pragma once
// The format of a run's time series, apart from when its rows are written and what they hold
// (io/run_output.cpp decides both: the cadence, the columns and their values). A format reads
// named columns and rows of values; a new one is a class implementing SeriesFormat.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace demmat::io {

// One value of a row: a number to `digits` significant digits, a whole number (a count, or a
// sum of counts held as a double), or a word (the stage's name).
struct SeriesValue {
    enum class Kind { number, whole, count, word } kind;
    double number = 0;
    int digits = 9;
    std::uint64_t count = 0;
    std::string word;

    static SeriesValue of(double x, int digits = 9) { return {Kind::number, x, digits, 0, {}}; }
    static SeriesValue whole_number(double x) { return {Kind::whole, x, 0, 0, {}}; }
    static SeriesValue of_count(std::uint64_t n) { return {Kind::count, 0, 0, n, {}}; }
    static SeriesValue of_word(std::string w) { return {Kind::word, 0, 0, 0, std::move(w)}; }
};

class SeriesFormat {
public:
    virtual ~SeriesFormat() = default;
    // A new series with these columns (replacing any earlier one).
    virtual void begin(const std::vector<std::string>& columns) = 0;
    // One row, a value per column; on disk when this returns (throws if it cannot be written).
    virtual void row(const std::vector<SeriesValue>& values) = 0;
    // Where the series ends now, for a checkpoint; continue_at() drops what was written after
    // such a position (a resumed run), refusing a series that does not reach it. Until then the
    // files are as they were.
    virtual std::uint64_t position() const = 0;
    virtual void restore_position(std::uint64_t position) = 0;
    virtual void continue_at_position() = 0;
    virtual void flush() = 0;
    virtual void close() = 0;
};

// DIR/series.csv (io/csv_series.cpp): a header line of the columns' names, a line per row.
// Distributed, every rank formats each row (and counts its bytes) and only the root writes.
std::unique_ptr<SeriesFormat> csv_series(const std::string& dir, bool writes);

}  // namespace demmat::io
