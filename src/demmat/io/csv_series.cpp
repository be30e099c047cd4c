// series.csv: the run's time series as comma-separated text, a row a line, each number with the
// significant digits its column asks for (io/series_format.hpp).
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>

#include "demmat/io/series_format.hpp"

namespace demmat::io {
namespace {

namespace fs = std::filesystem;

class CsvSeries final : public SeriesFormat {
public:
    CsvSeries(std::string dir, bool writes)
        : dir_(std::move(dir)), path_((fs::path(dir_) / "series.csv").string()), writes_(writes) {}
    ~CsvSeries() override {
        if (file_) std::fclose(file_);
    }

    void begin(const std::vector<std::string>& columns) override {
        if (!writes_) return;
        file_ = std::fopen(path_.c_str(), "w");
        if (!file_) throw std::runtime_error(fmt::format("{}: cannot create the series file", path_));
        buffer_whole_rows();
        std::string header;
        for (const std::string& c : columns) header += (header.empty() ? "" : ",") + c;
        header += '\n';
        if (std::fwrite(header.data(), 1, header.size(), file_) != header.size())
            throw std::runtime_error(fmt::format("{}: cannot write the series file", path_));
        bytes_ = header.size();
    }

    void row(const std::vector<SeriesValue>& values) override {
        std::string line;
        for (std::size_t k = 0; k < values.size(); ++k) {
            if (k > 0) line += ',';
            const SeriesValue& v = values[k];
            switch (v.kind) {
                case SeriesValue::Kind::number: line += fmt::format("{:.{}g}", v.number, v.digits); break;
                case SeriesValue::Kind::whole: line += fmt::format("{:.0f}", v.number); break;
                case SeriesValue::Kind::count: line += fmt::format("{}", v.count); break;
                case SeriesValue::Kind::word: line += v.word; break;
            }
        }
        line += '\n';
        if (writes_ && (std::fwrite(line.data(), 1, line.size(), file_) != line.size() || std::fflush(file_) != 0))
            throw std::runtime_error(fmt::format("{}: cannot write the series file (disk full?)", dir_));
        bytes_ += line.size();
    }

    std::uint64_t position() const override { return bytes_; }
    void restore_position(std::uint64_t position) override { bytes_ = position; }

    // the series as it was at the checkpoint: rows written after it are dropped. Checked before
    // anything is changed, so a refused continuation leaves the file as it was.
    void continue_at_position() override {
        if (!writes_) return;
        std::error_code ec;
        if (!fs::is_regular_file(path_, ec) || fs::file_size(path_, ec) < bytes_)
            throw std::runtime_error(fmt::format("{}: missing or shorter than at the checkpoint: cannot continue it", path_));
        if (file_) std::fclose(file_);
        file_ = nullptr;
        fs::resize_file(path_, bytes_, ec);
        if (ec) throw std::runtime_error(fmt::format("{}: cannot truncate: {}", path_, ec.message()));
        file_ = std::fopen(path_.c_str(), "a");
        if (!file_) throw std::runtime_error(fmt::format("{}: cannot reopen the series file", path_));
        buffer_whole_rows();
    }

    void flush() override {
        if (file_) std::fflush(file_);
    }
    void close() override {
        if (!file_) return;
        std::fflush(file_);
        std::fclose(file_);
        file_ = nullptr;
    }

private:
    // a buffer larger than any row: each row reaches the file in one write(), so a kill leaves
    // whole rows only
    void buffer_whole_rows() { std::setvbuf(file_, nullptr, _IOFBF, 1 << 20); }

    std::string dir_, path_;
    bool writes_;
    std::FILE* file_ = nullptr;
    std::uint64_t bytes_ = 0;  // the series' length, on every rank
};

}  // namespace

std::unique_ptr<SeriesFormat> csv_series(const std::string& dir, bool writes) {
    return std::make_unique<CsvSeries>(dir, writes);
}

}  // namespace demmat::io
