// Fuzzes furrow construction and rasterization, the microstructure and the
// runtime with arbitrary parameters (NaN, infinities, points outside the UV
// square, tiny and odd texture sizes, unknown action units): every call must
// return a status, never crash, hang or read out of bounds.
#include <pelt/pelt.hpp>

#include <cstdint>
#include <cstring>
#include <vector>

namespace {
struct reader {
    const std::uint8_t* data;
    std::size_t size, pos = 0;
    std::uint8_t byte() { return pos < size ? data[pos++] : 0; }
    float real() {
        std::uint32_t bits = 0;
        for (int k = 0; k < 4; ++k) bits |= std::uint32_t(byte()) << (8 * k);
        if ((bits & 7u) < 5u) return float(bits >> 8) / float(1u << 24) * 1.5f - 0.25f;  // mostly in range
        float f;
        std::memcpy(&f, &bits, 4);
        return f;
    }
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    reader r{data, size};
    const std::uint32_t w = 1 + r.byte() % 64, h = 1 + r.byte() % 64;
    pelt::furrow_params p;
    p.interpolate = r.byte() & 1;
    p.band = r.real();
    p.mode = static_cast<pelt::band_mode>(r.byte() % 4);
    p.band_min = r.real();
    p.groove = r.real();
    p.bulge = r.real();
    p.sharpness = r.real() * 8.0f;
    p.depth = r.real();
    p.end_taper = r.real() * 0.5f;
    p.deviation = r.real() * 0.1f;
    p.deviation_wavelength = r.real();
    p.random_knots = r.byte();
    p.seed = r.byte();
    std::vector<glm::vec2> pts(r.byte() % 8);
    for (auto& q : pts) q = {r.real(), r.real()};
    auto f = pelt::make_furrow(pts.data(), pts.size(), p, w, h);
    if (f) {
        pelt::furrow_stamp s;
        pelt::pixel_rect clip{r.byte() % 64u, r.byte() % 64u, r.byte() % 80u, r.byte() % 80u};
        (void)pelt::rasterize_furrow(s, *f, (r.byte() & 1) ? &clip : nullptr);
    }
    pelt::microstructure_params mp;
    mp.width = w;
    mp.height = h;
    mp.edge_size = r.real() * 40.0f;
    mp.levels = r.byte() % 4;
    mp.subdivision = r.real();
    mp.jitter = r.real();
    mp.ridge_shape = r.real() * 4.0f;
    mp.seed = r.byte();
    (void)pelt::make_microstructure(mp);

    pelt::image_rgba8 base;
    if (!pelt::resize_image(base, w, h, 4, std::uint8_t(r.byte())).ok()) return 0;
    pelt::runtime_furrow rf;
    rf.points = pts.data();
    rf.point_count = pts.size();
    rf.params = p;
    rf.rest = r.real();
    const std::uint32_t region = 0;
    pelt::texture_region reg{"r", {0, 0, w, h}};
    rf.region = (r.byte() & 1) ? region : pelt::no_texture_region;
    pelt::action_unit_binding au{int(r.byte() % 30), &region, 1, nullptr, 0};
    pelt::runtime_setup setup;
    setup.base_color = &base;
    setup.furrows = &rf;
    setup.furrow_count = r.byte() & 1;
    setup.regions = &reg;
    setup.region_count = 1;
    setup.action_units = &au;
    setup.action_unit_count = r.byte() & 1;
    setup.params.tile_size = 1 + r.byte();
    setup.params.depth_quantum = r.real();
    auto rt = pelt::wrinkle_runtime::create(setup);
    if (rt) {
        for (int k = 0; k < 4; ++k) {
            (void)rt->set_action_unit(int(r.byte() % 30), r.real());
            (void)rt->set_age(r.real());
            (void)rt->update(r.real());
        }
        rt->recompute_all();
    }
    return 0;
}
