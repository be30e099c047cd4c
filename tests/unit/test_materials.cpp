// Materials: the mixing rules of eqs 19 and 26, the derived shear modulus, validation.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "demmat/model/material.hpp"

using namespace demmat;

namespace {

// Material A: E = 1e6 Pa, nu = 0.2, G not given -> G = E / (2 (1 + nu)) = 1e6 / 2.4 = 1250000/3 Pa.
MaterialDef material_a() {
    MaterialDef d;
    d.name = "rubber";
    d.youngs_modulus = 1e6;
    d.poisson_ratio = 0.2;
    d.gamma_n = 10.0;
    d.gamma_t = 0.2;
    d.friction = 0.5;
    d.density = 1000.0;
    return d;
}

// Material B: E = 3e5 Pa, nu = 0.3, G given explicitly as 5e4 Pa (not E / 2.6 = 115384.6).
MaterialDef material_b() {
    MaterialDef d;
    d.name = "foam";
    d.youngs_modulus = 3e5;
    d.poisson_ratio = 0.3;
    d.shear_modulus = 5e4;
    d.gamma_n = 40.0;
    d.gamma_t = 0.8;
    d.friction = 0.3;
    d.density = 200.0;
    return d;
}

double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

}  // namespace

TEST(Materials, ShearModulusDerivedWhenNotGiven) {
    MaterialTable t;
    const int a = t.add(material_a());
    // G = E / (2 (1 + nu)) = 1e6 / 2.4 = 416666.666... Pa
    EXPECT_LT(rel(t[a].shear_modulus, 416666.6666666667), 1e-14);
}

TEST(Materials, ExplicitShearModulusHonoured) {
    MaterialTable t;
    const int b = t.add(material_b());
    EXPECT_EQ(t[b].shear_modulus, 5e4);  // not E / (2 (1 + nu)) = 115384.6
}

TEST(Materials, MixingOfTwoDifferentMaterials) {
    MaterialTable t;
    const int a = t.add(material_a()), b = t.add(material_b());
    ASSERT_EQ(a, 0);
    ASSERT_EQ(b, 1);
    const PairParams& p = t.pair(a, b);
    // eq 19: E* = E_a E_b / (E_a (1 - nu_b^2) + E_b (1 - nu_a^2))
    //           = 1e6 * 3e5 / (1e6 * 0.91 + 3e5 * 0.96) = 3e11 / 1198000 = 250417.362270 Pa
    EXPECT_LT(rel(p.e_eff, 250417.36227045), 1e-12);
    // eq 26: G* = G_a G_b / (G_a (2 - nu_b) + G_b (2 - nu_a)), G_a = 1250000/3, G_b = 5e4
    //           = (6.25e10 / 3) / ((1250000/3) 1.7 + 5e4 1.8) = 6.25e10 / (2125000 + 270000)
    //           = 6.25e10 / 2395000 = 26096.0334029 Pa
    EXPECT_LT(rel(p.g_eff, 26096.0334029228), 1e-12);
    // documented choice: geometric means, sqrt(10 * 40) = 20, sqrt(0.2 * 0.8) = 0.4,
    // sqrt(0.5 * 0.3) = 0.3872983346
    EXPECT_LT(rel(p.gamma_n, 20.0), 1e-14);
    EXPECT_LT(rel(p.gamma_t, 0.4), 1e-14);
    EXPECT_LT(rel(p.friction, 0.3872983346207417), 1e-14);

    // the table is symmetric
    const PairParams& q = t.pair(b, a);
    EXPECT_DOUBLE_EQ(q.e_eff, p.e_eff);
    EXPECT_DOUBLE_EQ(q.g_eff, p.g_eff);
    EXPECT_DOUBLE_EQ(q.friction, p.friction);
}

TEST(Materials, MixingOfOneMaterialWithItself) {
    MaterialTable t;
    const int a = t.add(material_a()), b = t.add(material_b());
    // identical materials: E* = E / (2 (1 - nu^2)), G* = G / (2 (2 - nu))
    // A: 1e6 / (2 * 0.96) = 520833.333 Pa;  (1250000/3) / (2 * 1.8) = 115740.7407 Pa
    EXPECT_LT(rel(t.pair(a, a).e_eff, 520833.3333333333), 1e-13);
    EXPECT_LT(rel(t.pair(a, a).g_eff, 115740.7407407407), 1e-13);
    // B: 3e5 / (2 * 0.91) = 164835.1648 Pa;  5e4 / (2 * 1.7) = 14705.88235 Pa
    EXPECT_LT(rel(t.pair(b, b).e_eff, 164835.1648351648), 1e-13);
    EXPECT_LT(rel(t.pair(b, b).g_eff, 14705.88235294118), 1e-13);
    // a pair of one material keeps that material's own damping and friction
    EXPECT_LT(rel(t.pair(a, a).gamma_n, 10.0), 1e-14);
    EXPECT_LT(rel(t.pair(b, b).friction, 0.3), 1e-14);
}

TEST(Materials, FindByName) {
    MaterialTable t;
    t.add(material_a());
    t.add(material_b());
    EXPECT_EQ(t.find("rubber"), 0);
    EXPECT_EQ(t.find("foam"), 1);
    EXPECT_EQ(t.find("steel"), -1);
}

TEST(Materials, ValidateAcceptsPhysicalDefinitions) {
    EXPECT_EQ(validate(material_a()), "");
    EXPECT_EQ(validate(material_b()), "");
    for (double nu : {-0.99, -0.5, 0.0, 0.25, 0.49}) {
        MaterialDef d = material_a();
        d.poisson_ratio = nu;
        EXPECT_EQ(validate(d), "") << "nu = " << nu;
    }
    MaterialDef wall = material_a();
    wall.density = 0.0;  // a wall material may have no density
    wall.friction = 0.0;
    EXPECT_EQ(validate(wall), "");
}

TEST(Materials, ValidateRejectsPoissonRatioOutsideOpenInterval) {
    for (double nu : {-1.0, -1.5, 0.5, 0.6, std::numeric_limits<double>::quiet_NaN()}) {
        MaterialDef d = material_a();
        d.poisson_ratio = nu;
        const std::string err = validate(d);
        EXPECT_NE(err, "") << "nu = " << nu;
        EXPECT_NE(err.find("Poisson"), std::string::npos) << err;
    }
}

TEST(Materials, ValidateRejectsNonPositiveYoungsModulus) {
    for (double e : {-1e6, 0.0, std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN()}) {
        MaterialDef d = material_a();
        d.youngs_modulus = e;
        const std::string err = validate(d);
        EXPECT_NE(err, "") << "E = " << e;
        EXPECT_NE(err.find("Young"), std::string::npos) << err;
    }
}

TEST(Materials, ValidateRejectsNegativeFrictionDensityDampingShear) {
    {
        MaterialDef d = material_a();
        d.friction = -0.1;
        EXPECT_NE(validate(d).find("friction"), std::string::npos);
    }
    {
        MaterialDef d = material_a();
        d.density = -1000.0;
        EXPECT_NE(validate(d).find("density"), std::string::npos);
    }
    {
        MaterialDef d = material_a();
        d.gamma_n = -1.0;
        EXPECT_NE(validate(d).find("gamma_n"), std::string::npos);
    }
    {
        MaterialDef d = material_a();
        d.gamma_t = -1.0;
        EXPECT_NE(validate(d).find("gamma_t"), std::string::npos);
    }
    {
        MaterialDef d = material_a();
        d.shear_modulus = -5.0;
        EXPECT_NE(validate(d).find("shear"), std::string::npos);
    }
}

TEST(Materials, TableAddThrowsWithTheMaterialsName) {
    MaterialTable t;
    MaterialDef d = material_b();
    d.name = "bad-glass";
    d.poisson_ratio = 0.7;
    try {
        t.add(d);
        FAIL() << "MaterialTable::add accepted nu = 0.7";
    } catch (const std::invalid_argument& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("bad-glass"), std::string::npos) << what;
        EXPECT_NE(what.find("Poisson"), std::string::npos) << what;
    }
    EXPECT_EQ(t.size(), 0);  // nothing was added

    d.poisson_ratio = 0.3;
    d.friction = -1;
    EXPECT_THROW(t.add(d), std::invalid_argument);
    EXPECT_EQ(t.size(), 0);
}

// The restitution e of a definition: (0, 1], not with gamma_n, and each pair's e in (0, 1]; a
// NaN is refused, not read as "not given". Without it (e < 0) the paper's gamma_n is read and
// the pair table is as before.
TEST(Materials, ValidateRestitution) {
    MaterialDef d = material_a();
    d.gamma_n = 0.0;
    for (double e : {0.01, 0.5, 1.0}) {
        d.restitution = e;
        EXPECT_TRUE(validate(d).empty()) << e << ": " << validate(d);
    }
    for (double e : {0.0, 1.0001, std::numeric_limits<double>::quiet_NaN()}) {
        d.restitution = e;
        EXPECT_NE(validate(d).find("restitution"), std::string::npos) << e;
    }
    d.restitution = 0.5;
    d.gamma_n = 1.0;
    EXPECT_NE(validate(d).find("not both"), std::string::npos);
    d.gamma_n = 0.0;
    d.pair_restitution.push_back({"steel", 0.0});
    EXPECT_NE(validate(d).find("steel"), std::string::npos);
    MaterialTable t;
    t.add(material_a());
    EXPECT_EQ(t.pair(0, 0).restitution, -1.0);
    EXPECT_EQ(t.pair(0, 0).damping_alpha, 0.0);
}

// A material replaced between steps: the pairs are mixed again from it; a bad definition, a
// new name or a new density is refused with the table unchanged.
TEST(Materials, ReplaceRemixesThePairsOrLeavesTheTableUnchanged) {
    MaterialTable t;
    t.add(material_a());
    t.add(material_b());
    MaterialDef stiffer = material_a();
    stiffer.youngs_modulus = 4e6;
    stiffer.friction = 0.2;
    t.replace(0, stiffer);
    MaterialTable fresh;
    fresh.add(stiffer);
    fresh.add(material_b());
    for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b) {
            EXPECT_EQ(t.pair(a, b).e_eff, fresh.pair(a, b).e_eff);
            EXPECT_EQ(t.pair(a, b).g_eff, fresh.pair(a, b).g_eff);
            EXPECT_EQ(t.pair(a, b).friction, fresh.pair(a, b).friction);
        }
    EXPECT_EQ(t[0].shear_modulus, 4e6 / 2.4);  // G derived again from the new E

    const PairParams before = t.pair(0, 1);
    MaterialDef bad = stiffer;
    bad.poisson_ratio = 0.7;
    EXPECT_THROW(t.replace(0, bad), std::invalid_argument);
    MaterialDef renamed = stiffer;
    renamed.name = "other";
    EXPECT_THROW(t.replace(0, renamed), std::invalid_argument);
    MaterialDef denser = stiffer;
    denser.density = 2000.0;
    try {
        t.replace(0, denser);
        FAIL() << "a density change was accepted";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("density"), std::string::npos) << e.what();
    }
    MaterialDef with_e = stiffer;  // e where the law reads gamma_n: refused by the pair rule
    with_e.gamma_n = 0.0;
    with_e.restitution = 0.5;
    EXPECT_THROW(t.replace(0, with_e), std::invalid_argument);
    EXPECT_EQ(t.pair(0, 1).e_eff, before.e_eff);
    EXPECT_EQ(t[0].def.youngs_modulus, 4e6);
    EXPECT_EQ(t[0].def.restitution, -1.0);
    EXPECT_THROW(t.replace(2, stiffer), std::invalid_argument);
}
