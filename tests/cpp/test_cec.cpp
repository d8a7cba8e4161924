// CEC2017 / CEC2022 against the organisers' reference values (every row), batch against
// per-point evaluation, data checksums, error cases.
#include <doctest/doctest.h>

#include "miso/problems/cec2017.hpp"
#include "miso/problems/cec2022.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <random>
#include <memory>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

namespace {

const std::string kRef = std::string(MISO_REFERENCE_DIR) + "/cec";
const std::string kData = MISO_DATA_DIR;

struct Case {
    std::vector<miso::Vec> x;
    std::vector<double> f;
};
using Key = std::tuple<std::string, int, int>;

std::vector<std::string> split(const std::string& s, char sep) {
    std::vector<std::string> out;
    std::string item;
    std::istringstream is(s);
    while (std::getline(is, item, sep)) out.push_back(item);
    return out;
}

// values.csv: suite,func,dim,point_id,f ; points.csv: suite,func,dim,point_id,x (space-separated)
std::map<Key, Case> read_reference() {
    std::map<Key, Case> cases;
    std::ifstream pv(kRef + "/values.csv"), pp(kRef + "/points.csv");
    REQUIRE_MESSAGE(pv.good(), "reference values missing: " << kRef);
    REQUIRE(pp.good());
    std::string line;
    std::getline(pv, line);
    while (std::getline(pv, line)) {
        auto c = split(line, ',');
        auto& cs = cases[{c[0], std::stoi(c[1]), std::stoi(c[2])}];
        const std::size_t id = std::stoul(c[3]);
        if (cs.f.size() <= id) cs.f.resize(id + 1);
        cs.f[id] = std::strtod(c[4].c_str(), nullptr);
    }
    std::getline(pp, line);
    while (std::getline(pp, line)) {
        auto c = split(line, ',');
        const int dim = std::stoi(c[2]);
        auto& cs = cases[{c[0], std::stoi(c[1]), dim}];
        const std::size_t id = std::stoul(c[3]);
        if (cs.x.size() <= id) cs.x.resize(id + 1);
        std::istringstream xs(c[4]);
        miso::Vec x(dim);
        for (int i = 0; i < dim; ++i) {
            std::string tok;
            xs >> tok;
            x[i] = std::strtod(tok.c_str(), nullptr);
        }
        cs.x[id] = x;
    }
    return cases;
}

std::unique_ptr<miso::CecProblem> make(const std::string& suite, int func, int dim, const std::string& dir = "") {
    if (suite == "cec2017") return std::make_unique<miso::Cec2017>(func, dim, dir);
    return std::make_unique<miso::Cec2022>(func, dim, dir);
}

bool close(double got, double want, double rel = 1e-10, double abs_small = 1e-8) {
    if (std::isnan(want)) return std::isnan(got);
    if (std::isinf(want)) return got == want;
    if (std::fabs(want) < 1.0) return std::fabs(got - want) <= abs_small;
    return std::fabs(got - want) <= rel * std::fabs(want);
}

template <class F>
std::string message(F&& f) {
    try {
        f();
    } catch (const std::exception& e) {
        return e.what();
    }
    return "";
}

}  // namespace

// Restores the process-wide kernel when a test that switches it ends.
struct KernelGuard {
    miso::CecKernel saved = miso::cec_kernel();
    ~KernelGuard() { miso::set_cec_kernel(saved); }
};

TEST_CASE("every official reference value is reproduced by every kernel, per point and in batch") {
    const auto cases = read_reference();
    CHECK(cases.size() == 190);
    KernelGuard guard;
    for (miso::CecKernel kernel : miso::cec_kernels_available()) {
        const std::string kname = miso::cec_kernel_name(kernel);
        CAPTURE(kname);
        miso::set_cec_kernel(kernel);
        int checked = 0, exact = 0, same = 0;
        double worst = 0.0;
        std::string worst_case;
        for (const auto& [key, cs] : cases) {
            const auto& [suite, func, dim] = key;
            CAPTURE(suite);
            CAPTURE(func);
            CAPTURE(dim);
            REQUIRE(cs.x.size() == cs.f.size());
            const auto p = make(suite, func, dim);
            miso::Mat X(dim, Eigen::Index(cs.x.size()));
            for (std::size_t k = 0; k < cs.x.size(); ++k) X.col(Eigen::Index(k)) = cs.x[k];
            miso::Vec fb(X.cols()), fp(X.cols());
            p->evaluate_batch(X, fb);
            p->evaluate_plain(X, fp);
            for (std::size_t k = 0; k < cs.x.size(); ++k) {
                CAPTURE(k);
                const double f1 = p->evaluate(cs.x[k]);
                CHECK(close(f1, cs.f[k]));
                CHECK(fp[Eigen::Index(k)] == cs.f[k]);  // the organisers' loop, bit for bit
                CHECK(close(fb[Eigen::Index(k)], f1, 1e-12, 1e-12));
                const double err = std::fabs(f1 - cs.f[k]) / std::max(1.0, std::fabs(cs.f[k]));
                if (f1 == cs.f[k]) ++exact;
                if (f1 == fb[Eigen::Index(k)]) ++same;
                if (err > worst) {
                    worst = err;
                    worst_case = p->name() + " point " + std::to_string(k);
                }
                ++checked;
            }
        }
        CHECK(checked == 1140);
        if (kernel == miso::CecKernel::Plain) CHECK(exact == 1140);
        MESSAGE(std::string(miso::cec_kernel_name(kernel)) << ": " << exact << " of " << checked
                                              << " values bit-identical to the official ones; worst relative error "
                                              << worst << " at " << worst_case << "; batch == per point bit for bit in "
                                              << same << " of " << checked);
    }
}

TEST_CASE("kernels: the differences between them are bounded; none depends on the batch") {
    // Random points, points near the optimum and near the box corners, for every case. Each
    // available kernel against the organisers' loop (Plain): within the official 1e-10 relative
    // (docs/cec.md gives the measured worst and where it comes from: rounding differences
    // amplified by HGBat's sqrt(|r2^2 - s^2|) close to o). AVX2 and AVX-512 compile the same
    // operations in the same order and only widen the vectors across points, so where both
    // exist they must agree bit for bit. A point's value must not depend
    // on the batch it is evaluated in (size, position): that is what makes results independent
    // of the thread count.
    std::mt19937_64 gen(11);
    std::uniform_real_distribution<double> u(-100.0, 100.0), e(-1.0, 1.0);
    const auto kernels = miso::cec_kernels_available();
    std::map<miso::CecKernel, double> worst;
    std::map<miso::CecKernel, std::string> worst_at;
    long compared = 0;
    auto run = [&](const miso::CecProblem& p) {
        const Eigen::Index d = p.dim(), n = 70;
        miso::Mat X(d, n);
        for (Eigen::Index j = 0; j < n; ++j)
            for (Eigen::Index i = 0; i < d; ++i) {
                const double o = p.shift()[i];
                if (j < 40)
                    X(i, j) = u(gen);
                else if (j < 60)
                    X(i, j) = o + e(gen) * std::pow(10.0, -double(j - 40) / 2.0);
                else
                    X(i, j) = (e(gen) < 0 ? -100.0 : 100.0) - e(gen) * 1e-3;
            }
        miso::Vec ref(n);
        p.evaluate_plain(X, ref);
        std::map<miso::CecKernel, miso::Vec> got;
        for (miso::CecKernel k : kernels) {
            CAPTURE(p.name());
            const std::string kname = miso::cec_kernel_name(k);
            CAPTURE(kname);
            miso::Vec f(n);
            p.evaluate_with(k, X, f);
            for (Eigen::Index j = 0; j < n; ++j) {
                const double rel = std::fabs(f[j] - ref[j]) / std::max(1.0, std::fabs(ref[j]));
                CHECK(close(f[j], ref[j]));
                if (rel > worst[k]) {
                    worst[k] = rel;
                    worst_at[k] = p.name() + (j < 40 ? " (random point)" : j < 60 ? " (near o)" : " (near a corner)");
                }
            }
            // The same points in other batches: reversed, in blocks of 1, 3 and 17 columns.
            for (Eigen::Index width : {Eigen::Index(1), Eigen::Index(3), Eigen::Index(17)}) {
                miso::Mat R = X.rowwise().reverse();
                for (Eigen::Index j0 = 0; j0 < n; j0 += width) {
                    const Eigen::Index w = std::min(width, n - j0);
                    miso::Vec g(w);
                    p.evaluate_with(k, R.middleCols(j0, w), g);
                    for (Eigen::Index j = 0; j < w; ++j) CHECK(g[j] == f[n - 1 - (j0 + j)]);
                }
            }
            got[k] = f;
            compared += n;
        }
        if (got.count(miso::CecKernel::Avx2) && got.count(miso::CecKernel::Avx512))
            CHECK((got[miso::CecKernel::Avx2].array() == got[miso::CecKernel::Avx512].array()).all());
    };
    for (auto [f, d] : miso::Cec2017::available()) run(miso::Cec2017(f, d));
    for (auto [f, d] : miso::Cec2022::available()) run(miso::Cec2022(f, d));
    for (auto& [k, w] : worst)
        MESSAGE(std::string(miso::cec_kernel_name(k)) << ": worst relative difference to the organisers' loop " << w
                                                       << " at " << worst_at[k]);
    CHECK(compared > 0);
}

// The CPU's own flags (Linux), read independently of the library's detection.
static std::vector<std::string> cpu_flags() {
    std::ifstream in("/proc/cpuinfo");
    std::string line;
    while (std::getline(in, line))
        if (line.rfind("flags", 0) == 0) {
            std::istringstream words(line.substr(line.find(':') + 1));
            return {std::istream_iterator<std::string>(words), std::istream_iterator<std::string>()};
        }
    return {};
}

TEST_CASE("every kernel this CPU's flags allow is available (and so run by the tests above)") {
    const auto flags = cpu_flags();
    if (flags.empty()) {
        MESSAGE("no /proc/cpuinfo flags: the available kernels are the library's own detection");
        return;
    }
    auto has = [&](const char* f) { return std::find(flags.begin(), flags.end(), f) != flags.end(); };
    std::vector<miso::CecKernel> want{miso::CecKernel::Plain, miso::CecKernel::Generic};
#if defined(MISO_CEC_X86_KERNELS)
    if (has("avx2") && has("fma")) want.push_back(miso::CecKernel::Avx2);
    if (has("avx2") && has("fma") && has("avx512f")) want.push_back(miso::CecKernel::Avx512);
#endif
    const auto got = miso::cec_kernels_available();
    std::string names;
    for (miso::CecKernel k : got) names += std::string(names.empty() ? "" : ", ") + miso::cec_kernel_name(k);
    MESSAGE("kernels run on this CPU: " << names);
    CHECK(got == want);
}

TEST_CASE("each vectorised kernel is compiled for its instruction set") {
    const auto builds = miso::cec_kernel_builds();
#if defined(MISO_CEC_X86_KERNELS)
    REQUIRE(builds.size() == 3);
#else
    REQUIRE(builds.size() == 1);
#endif
    const std::map<miso::CecKernel, std::string> isa{{miso::CecKernel::Generic, "baseline"},
                                                     {miso::CecKernel::Avx2, "avx2 fma"},
                                                     {miso::CecKernel::Avx512, "avx512f avx2 fma"}};
    for (const auto& [k, b] : builds) {
        CAPTURE(miso::cec_kernel_name(k));
        CHECK(b.isa == isa.at(k));
        // Header-only use: the kernels are compiled in the including source file.
        CHECK(std::filesystem::path(b.unit).filename() == "test_cec.cpp");
    }
}

TEST_CASE("kernel selection: available kernels, MISO_CEC_KERNEL, unsupported choices") {
    const auto kernels = miso::cec_kernels_available();
    REQUIRE(kernels.size() >= 2);
    CHECK(kernels[0] == miso::CecKernel::Plain);
    CHECK(kernels[1] == miso::CecKernel::Generic);
    CHECK(std::find(kernels.begin(), kernels.end(), miso::cec_kernel()) != kernels.end());
    {
        KernelGuard guard;
        for (miso::CecKernel k : kernels) {
            miso::set_cec_kernel(k);
            CHECK(miso::cec_kernel() == k);
        }
    }
    for (miso::CecKernel k : {miso::CecKernel::Avx2, miso::CecKernel::Avx512}) {
        if (std::find(kernels.begin(), kernels.end(), k) != kernels.end()) continue;
        MESSAGE("kernel " << std::string(miso::cec_kernel_name(k)) << " not available on this CPU: not tested here");
        CHECK(message([k] { miso::set_cec_kernel(k); }).find(std::string(miso::cec_kernel_name(k)) + " is not supported") !=
              std::string::npos);
        miso::Cec2017 p(1, 10);
        miso::Vec f(1);
        CHECK_THROWS_AS(p.evaluate_with(k, miso::Mat::Zero(10, 1), f), std::invalid_argument);
    }
    const char* old = std::getenv("MISO_CEC_KERNEL");
    const std::string saved = old ? old : "";
    setenv("MISO_CEC_KERNEL", "generic", 1);
    CHECK(miso::detail::cec::cec_kernel_from_environment() == miso::CecKernel::Generic);
    setenv("MISO_CEC_KERNEL", "plain", 1);
    CHECK(miso::detail::cec::cec_kernel_from_environment() == miso::CecKernel::Plain);
    setenv("MISO_CEC_KERNEL", "sse9", 1);
    CHECK(message([] { miso::detail::cec::cec_kernel_from_environment(); }).find("got 'sse9'") != std::string::npos);
    if (old)
        setenv("MISO_CEC_KERNEL", saved.c_str(), 1);
    else
        unsetenv("MISO_CEC_KERNEL");
}

TEST_CASE("f(o) is the bias, except the documented CEC2017 F9 offset; F9's minimum is at o + M^-1 1") {
    for (auto [f, d] : miso::Cec2017::available()) {
        miso::Cec2017 p(f, d);
        CAPTURE(p.name());
        REQUIRE(p.optimum().has_value());
        CHECK(*p.optimum() == doctest::Approx(100.0 * f));
        const double fo = p.evaluate(p.shift());
        if (f == 9)
            CHECK(fo - 900.0 > 0.7);  // w = 1 + (z - 1)/4 in their code
        else
            CHECK(std::fabs(fo - *p.optimum()) < 1e-9);
        const double fx = p.evaluate(*p.optimum_x());
        CHECK(std::fabs(fx - *p.optimum()) < 1e-9);
        CHECK((p.optimum_x()->array().abs() <= 100.0).all());
    }
    const double biases[] = {300, 400, 600, 800, 900, 1800, 2000, 2200, 2300, 2400, 2600, 2700};
    for (auto [f, d] : miso::Cec2022::available()) {
        miso::Cec2022 p(f, d);
        CAPTURE(p.name());
        CHECK(*p.optimum() == biases[f - 1]);
        CHECK(std::fabs(p.evaluate(p.shift()) - biases[f - 1]) < 1e-9);
    }
}

TEST_CASE("problem metadata") {
    miso::Cec2017 p(5, 30);
    CHECK(p.name() == "CEC2017-F5-D30");
    CHECK(p.dim() == 30);
    CHECK((p.lower().array() == -100.0).all());
    CHECK((p.upper().array() == 100.0).all());
    CHECK(p.thread_safe());
    CHECK(miso::Cec2022(12, 20).name() == "CEC2022-F12-D20");
    CHECK(miso::Cec2017::available().size() == 157);
    CHECK(miso::Cec2022::available().size() == 33);
}

TEST_CASE("batch of many points equals per-point values, also with an empty batch") {
    miso::Cec2017 p(29, 30);
    miso::Mat X = miso::Mat::Random(30, 64) * 100.0;
    miso::Vec f(64);
    p.evaluate_batch(X, f);
    for (int j = 0; j < 64; ++j) CHECK(close(f[j], p.evaluate(X.col(j)), 1e-12, 1e-12));
    miso::Mat E(30, 0);
    miso::Vec fe(0);
    p.evaluate_batch(E, fe);
}

TEST_CASE("bad input: function, dimension, vector length") {
    CHECK(message([] { miso::Cec2017(0, 10); }).find("1..30, got 0") != std::string::npos);
    CHECK(message([] { miso::Cec2017(31, 10); }).find("1..30, got 31") != std::string::npos);
    CHECK(message([] { miso::Cec2022(13, 10); }).find("1..12, got 13") != std::string::npos);
    CHECK(message([] { miso::Cec2017(1, 5); }).find("one of 2, 10, 20, 30, 50, 100, got 5") != std::string::npos);
    const std::string m11 = message([] { miso::Cec2017(11, 20); });
    CHECK(m11.find("F11 is not defined at D=20") != std::string::npos);
    CHECK(m11.find("10, 30, 50, 100") != std::string::npos);
    CHECK(message([] { miso::Cec2017(20, 2); }).find("10, 20, 30, 50, 100") != std::string::npos);
    CHECK(message([] { miso::Cec2017(29, 2); }).find("not defined at D=2") != std::string::npos);
    CHECK(message([] { miso::Cec2022(7, 2); }).find("F7 is not defined at D=2") != std::string::npos);
    CHECK(message([] { miso::Cec2022(1, 30); }).find("one of 2, 10, 20, got 30") != std::string::npos);
    CHECK_THROWS_AS(miso::Cec2017(1, 5), std::invalid_argument);
    miso::Cec2017 p(3, 10);
    CHECK_THROWS_AS(p.evaluate(miso::Vec::Zero(9)), std::invalid_argument);
    CHECK(message([&] { p.evaluate(miso::Vec::Zero(11)); }).find("x has 11 entries, expected 10") != std::string::npos);
    miso::Vec f(3);
    CHECK_THROWS_AS(p.evaluate_batch(miso::Mat::Zero(9, 3), f), std::invalid_argument);
    CHECK_THROWS_AS(p.evaluate_batch(miso::Mat::Zero(10, 4), f), std::invalid_argument);
}

TEST_CASE("NaN in x gives NaN for every function, never a crash") {
    for (auto [f, d] : miso::Cec2017::available()) {
        if (d != 10) continue;
        miso::Cec2017 p(f, d);
        miso::Vec x = p.shift();
        x[3] = std::nan("");
        CAPTURE(p.name());
        CHECK(std::isnan(p.evaluate(x)));
    }
    for (auto [f, d] : miso::Cec2022::available()) {
        if (d != 10) continue;
        miso::Cec2022 p(f, d);
        miso::Vec x = miso::Vec::Constant(10, std::nan(""));
        CHECK(std::isnan(p.evaluate(x)));
    }
}

TEST_CASE("shipped data match their checksums; missing or damaged files are named") {
    // SHA256SUMS lists crc32=<hex> for every file; the loader verifies the CRC-32 trailer.
    std::ifstream sums(kData + "/cec/SHA256SUMS");
    REQUIRE(sums.good());
    std::string line;
    int files = 0;
    while (std::getline(sums, line)) {
        std::istringstream is(line);
        std::string sha, name, crc;
        is >> sha >> name >> crc;
        std::ifstream in(kData + "/cec/" + name, std::ios::binary);
        std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        REQUIRE(bytes.size() > 4);
        const std::uint32_t computed = miso::detail::crc32(bytes.data(), bytes.size() - 4);
        char hex[16];
        std::snprintf(hex, sizeof hex, "%08x", computed);
        CHECK(crc == "crc32=" + std::string(hex));
        CHECK(computed == miso::detail::read_u32(bytes.data() + bytes.size() - 4));
        ++files;
    }
    CHECK(files == 2);

    // A damaged copy: one flipped byte in the middle.
    const std::filesystem::path tmp =
        std::filesystem::temp_directory_path() / ("miso-test-cec-" + std::to_string(std::random_device{}()));
    std::filesystem::create_directories(tmp / "cec");
    const std::string dir = tmp.string();
    {
        std::ifstream in(kData + "/cec/cec2022.bin", std::ios::binary);
        std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        bytes[bytes.size() / 2] ^= 0x5A;
        std::ofstream out(dir + "/cec/cec2022.bin", std::ios::binary);
        out.write(bytes.data(), std::streamsize(bytes.size()));
    }
    const std::string bad = message([&] { miso::Cec2022(1, 10, dir); });
    CHECK(bad.find(dir + "/cec/cec2022.bin") != std::string::npos);
    CHECK(bad.find("damaged") != std::string::npos);
    const std::string missing = message([&] { miso::Cec2017(1, 10, dir); });
    CHECK(missing.find("cec2017.bin") != std::string::npos);
    std::filesystem::remove_all(tmp);
}

TEST_CASE("data directory: explicit argument, then MISO_CEC_DATA") {
    CHECK(miso::cec_data_dir("/some/where") == "/some/where");
    setenv("MISO_CEC_DATA", kData.c_str(), 1);
    CHECK(miso::cec_data_dir() == kData);
    CHECK(miso::Cec2022(1, 10).name() == "CEC2022-F1-D10");
    unsetenv("MISO_CEC_DATA");
    CHECK(miso::cec_data_dir() == kData);  // the build tree's data directory
    // The cec/ directory itself is accepted as well.
    CHECK(miso::Cec2022(2, 10, kData + "/cec").name() == "CEC2022-F2-D10");
}
