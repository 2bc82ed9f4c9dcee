#include "pelt/io/off_obj.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <dirent.h>
#include <string>
#include <vector>

namespace {

std::string msg(const pelt::status& s) { return s.message(); }

template <class R>
std::string error_of(const R& r) {
    return r.has_value() ? std::string("(no error)") : std::string(r.error().message());
}

pelt::result<pelt::mesh> off(const std::string& s) { return pelt::read_off_from_memory(s.data(), s.size()); }
pelt::result<pelt::mesh> obj(const std::string& s) { return pelt::read_obj_from_memory(s.data(), s.size()); }
pelt::result<pelt::mesh> stl(const std::string& s) { return pelt::read_stl_from_memory(s.data(), s.size()); }
pelt::result<pelt::mesh> ply(const std::string& s) { return pelt::read_ply_from_memory(s.data(), s.size()); }

const char* cube_off =
    "OFF\n# a unit cube, quads\n8 6 12\n"
    "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
    "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 1 2 6 5\n4 2 3 7 6\n4 3 0 4 7\n";

}  // namespace

TEST(off_obj, off_cube_is_triangulated_closed_and_oriented) {
    auto m = off(cube_off);
    ASSERT_TRUE(m.has_value()) << error_of(m);
    EXPECT_EQ(m->vertex_count(), 8u);
    EXPECT_EQ(m->triangle_count(), 12u);
    auto topo = pelt::analyze_topology(pelt::view_of(*m));
    ASSERT_TRUE(topo.has_value());
    EXPECT_TRUE(topo->closed());
    EXPECT_TRUE(topo->manifold());
    EXPECT_TRUE(topo->oriented());
    EXPECT_EQ(topo->euler_characteristic, 2);
    EXPECT_EQ(m->positions[6], glm::vec3(1, 1, 1));
}

TEST(off_obj, off_variants_and_counts_on_the_header_line) {
    auto a = off("OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
    ASSERT_TRUE(a.has_value()) << error_of(a);
    EXPECT_EQ(a->triangle_count(), 1u);
    auto n = off("NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2 255 0 0\n");
    ASSERT_TRUE(n.has_value()) << error_of(n);
    ASSERT_EQ(n->normals.size(), 3u);
    EXPECT_EQ(n->normals[1], glm::vec3(0, 0, 1));
    auto c = off("COFF\n3 1 0\n0 0 0 1 0 0 1\n1 0 0 1 0 0 1\n0 1 0 1 0 0 1\n3 0 1 2\n");
    ASSERT_TRUE(c.has_value()) << error_of(c);
    auto st = off("STOFF\n3 1 0\n0 0 0 0 0\n1 0 0 1 0\n0 1 0 0 1\n3 0 1 2\n");
    ASSERT_TRUE(st.has_value()) << error_of(st);
    ASSERT_EQ(st->uvs.size(), 3u);
    EXPECT_EQ(st->uvs[2], glm::vec2(0, 1));
}

TEST(off_obj, off_errors_name_the_line) {
    EXPECT_NE(error_of(off("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n")).find("line 6: face 0 refers to vertex 7"),
              std::string::npos);
    EXPECT_NE(error_of(off("OFF\n3 1 0\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n")).find("line 4"), std::string::npos);
    EXPECT_NE(error_of(off("OFF\n3 1 0\n0 0 0\n1 0\n")).find("vertex 1 needs 3 coordinates"), std::string::npos);
    EXPECT_NE(error_of(off("OFF\n9999999 1 0\n0 0 0\n")).find("cannot fit"), std::string::npos);
    EXPECT_NE(error_of(off("OFF\n-1 1 0\n")).find("negative"), std::string::npos);
    EXPECT_NE(error_of(off("PLY\n")).find("not an OFF file"), std::string::npos);
    EXPECT_NE(error_of(off("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n")).find("2 corners"), std::string::npos);
    EXPECT_NE(error_of(off("OFF BINARY\n")).find("binary OFF"), std::string::npos);
    EXPECT_FALSE(off("").has_value());
    EXPECT_NE(error_of(off("OFF\n0 0 0\n")).find("no vertices"), std::string::npos);
}

TEST(off_obj, obj_welds_corners_and_keeps_uvs_and_normals) {
    const char* text =
        "# two triangles sharing an edge\nmtllib x.mtl\no quad\n"
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
        "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n"
        "usemtl skin\ns 1\nf 1/1/1 2/2/1 3/3/1\nf -4/-4/-1 -2/-2/-1 -1/-1/-1\n";
    auto m = obj(text);
    ASSERT_TRUE(m.has_value()) << error_of(m);
    EXPECT_EQ(m->vertex_count(), 4u);
    EXPECT_EQ(m->triangle_count(), 2u);
    ASSERT_EQ(m->uvs.size(), 4u);
    ASSERT_EQ(m->normals.size(), 4u);
    for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(m->uvs[i], glm::vec2(m->positions[i]));
    auto poly = obj("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\nf 1//1 2//1 3//1\nvn 0 0 1\n");
    EXPECT_FALSE(poly.has_value());  // vn 1 used before it is defined
    EXPECT_NE(error_of(poly).find("line 6"), std::string::npos) << error_of(poly);
    auto quad = obj("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
    ASSERT_TRUE(quad.has_value());
    EXPECT_EQ(quad->triangle_count(), 2u);
    EXPECT_TRUE(quad->uvs.empty());
}

TEST(off_obj, obj_errors_name_the_line) {
    EXPECT_NE(error_of(obj("v 0 0 0\nv 1 0 0\nf 1 2 3\n")).find("line 3: face refers to vertex 3"), std::string::npos);
    EXPECT_NE(error_of(obj("v 0 0\n")).find("line 1"), std::string::npos);
    EXPECT_NE(error_of(obj("v 0 0 0\nbogus 1\n")).find("line 2: unknown OBJ statement 'bogus'"), std::string::npos);
    EXPECT_NE(error_of(obj("v 0 0 0\nv 1 0 0\nf 1 2\n")).find("at least 3"), std::string::npos);
    EXPECT_NE(error_of(obj("v 0 0 0\n")).find("no faces"), std::string::npos);
    EXPECT_NE(error_of(obj("v 1e999 0 0\n")).find("not a finite"), std::string::npos);
    EXPECT_NE(error_of(obj("v 0 0 0\nf 1/x 1 1\n")).find("line 2"), std::string::npos);
}

TEST(off_obj, stl_binary_and_ascii) {
    std::string bin(84, '\0');
    const std::uint32_t n = 2;
    std::memcpy(&bin[80], &n, 4);
    const float tris[2][9] = {{0, 0, 0, 1, 0, 0, 0, 1, 0}, {1, 0, 0, 1, 1, 0, 0, 1, 0}};
    for (const auto& t : tris) {
        char rec[50] = {};
        std::memcpy(rec + 12, t, 36);
        bin.append(rec, 50);
    }
    auto b = stl(bin);
    ASSERT_TRUE(b.has_value()) << error_of(b);
    EXPECT_EQ(b->vertex_count(), 4u);  // welded
    EXPECT_EQ(b->triangle_count(), 2u);
    EXPECT_FALSE(stl(bin.substr(0, bin.size() - 1)).has_value());
    auto a = stl("solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n");
    ASSERT_TRUE(a.has_value()) << error_of(a);
    EXPECT_EQ(a->triangle_count(), 1u);
    EXPECT_NE(error_of(stl("solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\n")).find("line 6"),
              std::string::npos);
}

TEST(off_obj, ply_ascii_and_binary) {
    auto a = ply("ply\nformat ascii 1.0\ncomment x\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                 "property float u\nproperty float v\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                 "0 0 0 0 0\n1 0 0 1 0\n1 1 0 1 1\n0 1 0 0 1\n4 0 1 2 3\n");
    ASSERT_TRUE(a.has_value()) << error_of(a);
    EXPECT_EQ(a->triangle_count(), 2u);
    ASSERT_EQ(a->uvs.size(), 4u);
    EXPECT_EQ(a->uvs[2], glm::vec2(1, 1));
    std::string b = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                    "property float z\nelement face 1\nproperty list uchar uint vertex_indices\nend_header\n";
    const float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    b.append(reinterpret_cast<const char*>(v), sizeof(v));
    b.push_back(3);
    const std::uint32_t idx[3] = {0, 1, 2};
    b.append(reinterpret_cast<const char*>(idx), sizeof(idx));
    auto bm = ply(b);
    ASSERT_TRUE(bm.has_value()) << error_of(bm);
    EXPECT_EQ(bm->positions[1], glm::vec3(1, 0, 0));
    EXPECT_FALSE(ply(b.substr(0, b.size() - 2)).has_value());
    std::string bad = b;
    bad[bad.size() - 4] = 9;  // index 9 of 3
    EXPECT_NE(error_of(ply(bad)).find("refers to vertex 9"), std::string::npos);
}

TEST(off_obj, every_prefix_of_a_file_is_rejected_or_read_without_crashing) {
    const std::string text(cube_off);
    for (std::size_t n = 0; n < text.size(); ++n) {
        auto m = off(text.substr(0, n));
        if (m.has_value()) {
            EXPECT_TRUE(pelt::validate(pelt::view_of(*m)).ok());
        }
    }
}

// assimp's malformed and empty files: a clear error, no crash (the suite runs under ASan).
TEST(off_obj, assimp_invalid_models_give_clear_errors) {
    const char* dir = "/usr/share/assimp/models/invalid";
    DIR* d = opendir(dir);
    if (!d) GTEST_SKIP() << "assimp-testmodels is not installed";
    int checked = 0;
    while (dirent* e = readdir(d)) {
        const std::string name = e->d_name;
        if (name == "." || name == "..") continue;
        const std::string path = std::string(dir) + "/" + name;
        auto m = pelt::read_mesh(path.c_str());
        if (name.size() > 4 && (name.substr(name.size() - 4) == ".off" || name.substr(name.size() - 4) == ".obj" ||
                                name.substr(name.size() - 4) == ".ply" || name.substr(name.size() - 4) == ".stl")) {
            EXPECT_FALSE(m.has_value()) << path;
            EXPECT_GT(std::strlen(m.error().message()), 10u) << path;
            ++checked;
        } else {
            EXPECT_EQ(m.error().code(), pelt::errc::unsupported) << path;
        }
    }
    closedir(d);
    EXPECT_GE(checked, 4);
    auto invalid_off = pelt::read_off("/usr/share/assimp/models/OFF/invalid.off");
    EXPECT_FALSE(invalid_off.has_value());
}

TEST(off_obj, real_cgal_meshes_read_and_validate) {
    const char* names[] = {"bunny00.off", "femur.off", "bones.off", "ChineseDragon-10kv.off", "armadillo.off"};
    int found = 0;
    for (const char* n : names) {
        const std::string path = std::string(PELT_TEST_DATA_DIR) + "/data/meshes/" + n;
        std::FILE* f = std::fopen(path.c_str(), "rb");
        if (!f) continue;
        std::fclose(f);
        ++found;
        auto m = pelt::read_off(path.c_str());
        ASSERT_TRUE(m.has_value()) << path << ": " << error_of(m);
        EXPECT_TRUE(pelt::validate(pelt::view_of(*m)).ok()) << path;
        EXPECT_GT(m->triangle_count(), 100u) << path;
    }
    if (!found) GTEST_SKIP() << "libcgal-demo meshes are not unpacked";
}

TEST(off_obj, missing_file_and_unknown_extension) {
    auto m = pelt::read_off("/nonexistent/pelt.off");
    EXPECT_EQ(m.error().code(), pelt::errc::io_error);
    EXPECT_NE(std::string(m.error().message()).find("/nonexistent/pelt.off"), std::string::npos);
    EXPECT_EQ(pelt::read_mesh("x.fbx").error().code(), pelt::errc::unsupported);
    (void)msg;
}
