p='grasping/src/planner.cpp'
s=open(p).read()
old="""    // Level 0: distinct random top nodes.
    std::vector<int> tuple(static_cast<std::size_t>(f));
    std::vector<int> pool = top;
    for (int i = 0; i < f; ++i) {
      const auto k = rng.uniformIndex(pool.size());
      tuple[i] = pool[k];
      pool.erase(pool.begin() + static_cast<std::ptrdiff_t>(k));
    }"""
assert old in s
s=s.replace(old,old+"""
    static const double warm_p = std::getenv("TG_WARM") ? std::atof(std::getenv("TG_WARM")) : 0.0;
    static std::mutex warm_mutex;
    static std::map<std::pair<std::uint64_t, int>, std::vector<std::vector<int>>> warm;
    const auto warm_key = std::make_pair(object.contentHash(), static_cast<int>(o.objective));
    if (warm_p > 0) {
      std::lock_guard<std::mutex> lock(warm_mutex);
      auto& v = warm[warm_key];
      if (!v.empty() && rng.uniform01() < warm_p) tuple = v[rng.uniformIndex(v.size())];
    }
    std::vector<int> warm_l0;""")
old2="""      if (leaf) last_level.swap(seen);
"""
assert old2 in s
s=s.replace(old2,old2+"""      if (level == 0) warm_l0 = tuple;
""")
old3="""      result.epsilon_heuristic = std::sqrt(e2_heuristic);
      found = true;"""
assert old3 in s
s=s.replace(old3,old3+"""
      if (warm_p > 0) {
        std::lock_guard<std::mutex> lock(warm_mutex);
        warm[warm_key].push_back(warm_l0);
      }""")
s=s.replace("#include <cmath>\n","#include <cmath>\n#include <cstdlib>\n#include <map>\n#include <mutex>\n",1)
open(p,'w').write(s)
