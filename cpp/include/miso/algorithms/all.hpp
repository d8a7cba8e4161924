// The registry: every algorithm, one entry each, and the one place its name is spelled (the
// algorithm's name() is the registry name; the miso::opt names, the Python lists and the CLI
// all derive from this table). Adding an algorithm = its header, one entry here, its test and
// its doc (docs/architecture.md, "Adding an algorithm"). The tags and the paper column say
// which experiment lists an entry is in (core/registry.hpp).
#pragma once

#include "miso/algorithms/ao.hpp"
#include "miso/algorithms/avoa.hpp"
#include "miso/algorithms/cmaes.hpp"
#include "miso/algorithms/cpsogsa.hpp"
#include "miso/algorithms/csa.hpp"
#include "miso/algorithms/dbo.hpp"
#include "miso/algorithms/gwo.hpp"
#include "miso/algorithms/hho.hpp"
#include "miso/algorithms/jso.hpp"
#include "miso/algorithms/lshade.hpp"
#include "miso/algorithms/mfo.hpp"
#include "miso/algorithms/miso.hpp"
#include "miso/algorithms/nlopt_global.hpp"
#include "miso/algorithms/sca.hpp"
#include "miso/algorithms/so.hpp"
#include "miso/algorithms/woa.hpp"
#include "miso/core/external.hpp"
#include "miso/core/registry.hpp"

namespace miso {

inline const std::vector<AlgorithmInfo>& algorithms() {
    using MS = MultiStrategySnakeOptimizer;
    static const std::vector<AlgorithmInfo> table = {
        make_info([] { return std::make_unique<MS>(MS::Variant::miso); }, {"paper", "ablation", "paper_best", "proposed"}, 15),
        make_info([] { return std::make_unique<SnakeOptimizer>(); }, {"paper", "ablation", "paper_best", "baseline"}, 11),
        make_info([] { return std::make_unique<MS>(MS::Variant::dso); }, {"ablation"}, 12),
        make_info([] { return std::make_unique<MS>(MS::Variant::lso); }, {"ablation"}, 13),
        make_info([] { return std::make_unique<MS>(MS::Variant::bso); }, {"ablation"}, 14),
        make_info([] { return std::make_unique<GreyWolfOptimizer>(); }, {"paper", "paper_best"}, 1),
        make_info([] { return std::make_unique<SineCosineAlgorithm>(); }, {"paper"}, 2),
        make_info([] { return std::make_unique<WhaleOptimizationAlgorithm>(); }, {"paper"}, 3),
        make_info([] { return std::make_unique<HarrisHawksOptimization>(); }, {"paper"}, 4),
        make_info([] { return std::make_unique<MothFlameOptimization>(); }, {"paper"}, 5),
        make_info([] { return std::make_unique<AfricanVulturesOptimizer>(); }, {"paper", "paper_best"}, 6),
        make_info([] { return std::make_unique<ChameleonSwarmAlgorithm>(); }, {"paper", "paper_best"}, 7),
        make_info([] { return std::make_unique<CPSOGSA>(); }, {"paper"}, 8),
        make_info([] { return std::make_unique<AquilaOptimizer>(); }, {"paper"}, 9),
        make_info([] { return std::make_unique<DungBeetleOptimizer>(); }, {"paper"}, 10),
        make_info([] { return std::make_unique<LSHADE>(); }, {"sota"}),
        make_info([] { return std::make_unique<JSO>(); }, {"sota"}),
        make_info([] { return std::make_unique<CMAES>(); }, {"sota"}),
        make_info([] {
            return std::make_unique<NloptGlobal<NloptPopulationParams>>(
                NLOPT_GN_CRS2_LM, "NLopt's controlled random search with local mutation (Kaelo & Ali 2006)");
        }, {"nlopt"}),
        make_info([] {
            return std::make_unique<NloptGlobal<NloptPopulationParams>>(
                NLOPT_GN_ISRES, "NLopt's improved stochastic ranking evolution strategy (Runarsson & Yao 2005)");
        }, {"nlopt"}),
        make_info([] {
            return std::make_unique<NloptGlobal<NloptPopulationParams>>(
                NLOPT_GN_ESCH, "NLopt's ESCH evolutionary algorithm (da Silva Santos et al. 2010)");
        }, {"nlopt"}),
        make_info([] {
            return std::make_unique<NloptGlobal<NloptNoParams>>(
                NLOPT_GN_DIRECT_L, "NLopt's locally biased DIRECT (Gablonsky & Kelley 2001)");
        }, {"nlopt"}),
        make_info([] {
            return std::make_unique<NloptGlobal<NloptMlslParams>>(
                NLOPT_G_MLSL_LDS, "NLopt's multi-level single-linkage on a low-discrepancy sequence, with a "
                                  "derivative-free local method (Kan & Timmer 1987)");
        }, {"nlopt"}),
    };
    return table;
}

/// The methods registered at run time (register_algorithm), in registration order.
inline std::vector<AlgorithmInfo> registered_algorithms() {
    auto& r = detail::external_registry();
    std::lock_guard<std::mutex> lk(r.mutex);
    return r.entries;
}

/// Every method: the built-in table, then the methods registered at run time.
inline std::vector<AlgorithmInfo> all_algorithms() {
    std::vector<AlgorithmInfo> all = algorithms();
    for (auto& a : registered_algorithms()) all.push_back(std::move(a));
    return all;
}

/// Adds a method at run time (an ExternalAlgorithm, say) under its own name. A name that a
/// built-in or an already registered method has (case-insensitive) is refused.
inline void register_algorithm(AlgorithmInfo info) {
    if (info.name.empty() || !info.make) throw std::invalid_argument("register_algorithm: a name and a factory are needed");
    const std::string key = detail::lower_case(info.name);
    for (const auto& a : algorithms())
        if (detail::lower_case(a.name) == key)
            throw std::invalid_argument("method name '" + info.name + "' is taken by the built-in method " + a.name);
    auto& r = detail::external_registry();
    std::lock_guard<std::mutex> lk(r.mutex);
    for (const auto& a : r.entries)
        if (detail::lower_case(a.name) == key)
            throw std::invalid_argument("method name '" + info.name + "' is already registered (as " + a.name + ")");
    r.entries.push_back(std::move(info));
}

/// Removes a method registered at run time; false when there is none of that name.
inline bool unregister_algorithm(const std::string& name) {
    const std::string key = detail::lower_case(name);
    auto& r = detail::external_registry();
    std::lock_guard<std::mutex> lk(r.mutex);
    for (auto it = r.entries.begin(); it != r.entries.end(); ++it)
        if (detail::lower_case(it->name) == key) {
            r.entries.erase(it);
            return true;
        }
    return false;
}

/// A new optimizer by registry name (case-insensitive), e.g. "MISO", "so", "GWO", or the name of
/// a method registered at run time.
inline std::unique_ptr<Optimizer> make_optimizer(const std::string& name) {
    const std::string key = detail::lower_case(name);
    for (const auto& a : algorithms())
        if (detail::lower_case(a.name) == key) return a.make();
    std::function<std::unique_ptr<Optimizer>()> make;
    {
        auto& r = detail::external_registry();
        std::lock_guard<std::mutex> lk(r.mutex);
        for (const auto& a : r.entries)
            if (detail::lower_case(a.name) == key) make = a.make;
    }
    if (make) return make();
    return detail::find_algorithm(all_algorithms(), name).make();  // throws, listing every name
}

}  // namespace miso
