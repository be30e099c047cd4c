#include "demmat/run/resume_file.hpp"

#include <filesystem>
#include <fmt/format.h>
#include <sstream>
#include <stdexcept>
#include <toml++/toml.h>
#include <unistd.h>

#include "demmat/io/atomic_file.hpp"
#include "demmat/io/input_file.hpp"

namespace demmat::run {

namespace fs = std::filesystem;

namespace {

fs::path resume_path(const std::string& dir) { return fs::path(dir) / "resume.toml"; }

}  // namespace

ResumeInfo read_resume_file(const std::string& dir) {
    const std::string file = resume_path(dir).string();
    toml::table t;
    try {
        // a few hundred bytes; anything near the cap is not ours
        t = toml::parse(io::read_regular_file(file, 1 << 20), file);
    } catch (const io::InputFileError& e) {
        throw std::runtime_error(e.what());
    } catch (const toml::parse_error& e) {
        throw std::runtime_error(fmt::format("{}: {}", file, e.description()));
    }
    ResumeInfo info;
    const auto scenario = t["scenario"].value<std::string>();
    if (!scenario || scenario->empty()) throw std::runtime_error(fmt::format("{}: no scenario", file));
    const fs::path stored(*scenario);
    // relative to OUTDIR; absolute in the files of earlier demmat versions
    info.scenario = stored.is_absolute() ? stored.string() : (fs::path(dir) / stored).lexically_normal().string();
    if (const auto* a = t["overrides"].as_array())
        for (const auto& v : *a) info.overrides.push_back(v.value_or(std::string()));
    info.threads = static_cast<int>(t["threads"].value_or(std::int64_t{1}));
    if (const auto* a = t["attempts"].as_array())
        for (const auto& node : *a) {
            const auto* e = node.as_table();
            if (!e) continue;
            Attempt at;
            at.command = (*e)["command"].value_or(std::string());
            at.pid = static_cast<long>((*e)["pid"].value_or(std::int64_t{0}));
            at.host = (*e)["host"].value_or(std::string());
            at.from_step = static_cast<std::uint64_t>((*e)["from_step"].value_or(std::int64_t{0}));
            at.threads = static_cast<int>((*e)["threads"].value_or(std::int64_t{1}));
            at.status = (*e)["status"].value_or(std::string());
            at.message = (*e)["message"].value_or(std::string());
            info.attempts.push_back(std::move(at));
        }
    return info;
}

void write_resume_file(const std::string& dir, const ResumeInfo& info) {
    std::error_code ec;
    const fs::path outdir = fs::weakly_canonical(fs::absolute(dir), ec);
    const fs::path scenario = fs::weakly_canonical(fs::absolute(info.scenario), ec);
    const fs::path relative = scenario.lexically_relative(outdir);
    toml::array overrides;
    for (const auto& o : info.overrides) overrides.push_back(o);
    std::ostringstream text;
    text << toml::table{{"scenario", relative.empty() ? scenario.string() : relative.string()},
                        {"overrides", overrides},
                        {"threads", info.threads},
                        {"attempts", attempts_array(info.attempts)}}
         << "\n";
    io::write_text_atomically(resume_path(dir).string(), text.str());
}

toml::array attempts_array(const std::vector<Attempt>& attempts) {
    toml::array list;
    for (const auto& a : attempts)
        list.push_back(toml::table{{"command", a.command},
                                   {"pid", static_cast<std::int64_t>(a.pid)},
                                   {"host", a.host},
                                   {"from_step", static_cast<std::int64_t>(a.from_step)},
                                   {"threads", a.threads},
                                   {"status", a.status},
                                   {"message", a.message}});
    return list;
}

Attempt this_process(const std::string& command, std::uint64_t from_step, int threads) {
    Attempt a;
    a.command = command;
    a.pid = static_cast<long>(::getpid());
    char host[256] = "";
    ::gethostname(host, sizeof host - 1);
    a.host = host;
    a.from_step = from_step;
    a.threads = threads;
    return a;
}

}  // namespace demmat::run
