// SPDX-License-Identifier: MIT
#include "plume/render/Scene.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "plume/Error.h"
#include "plume/render/ColourMap.h"
#include "plume/render/OutputFile.h"

namespace plume::render {

using nlohmann::json;

const char* shadingName(Shading s) noexcept {
    switch (s) {
        case Shading::None:
            return "none";
        case Shading::Phong:
            return "phong";
        case Shading::Gooch:
            return "gooch";
    }
    return "?";
}

Shading parseShading(const std::string& name) {
    if (name == "none") return Shading::None;
    if (name == "phong") return Shading::Phong;
    if (name == "gooch") return Shading::Gooch;
    throw plume::UsageError("unknown shading '" + name + "' (none, phong, gooch)");
}

const char* colourRangeNote(const ParticleStyle& p) noexcept {
    if (p.colourRange) return "(fixed)";
    return p.autoRange == AutoRange::Percentiles ? "(1st-99th percentile)" : "(min-max)";
}

const char* renderModeName(RenderMode m) noexcept {
    switch (m) {
        case RenderMode::Volume:
            return "volume";
        case RenderMode::Spheres:
            return "spheres";
        case RenderMode::Points:
            return "points";
    }
    return "?";
}

RenderMode parseRenderMode(const std::string& name) {
    if (name == "volume") return RenderMode::Volume;
    if (name == "spheres") return RenderMode::Spheres;
    if (name == "points") return RenderMode::Points;
    throw plume::UsageError("unknown mode '" + name + "' (volume, spheres, points)");
}

std::optional<cache::ParticleRequest> Scene::particleRequest() const {
    if (mode == RenderMode::Volume) return std::nullopt;
    cache::ParticleRequest r;
    r.colour = particles.colourAttribute;
    if (mode == RenderMode::Spheres)
        r.radius = particles.radiusAttribute, r.tensor = particles.tensorAttribute;
    return r;
}

std::optional<cache::OcclusionParams> Scene::occlusionRequest(double radius, double k) const {
    if (!ambientOcclusion.enabled || !(radius > 0)) return std::nullopt;
    const double r0 = k > 0 ? radius / k : radius;
    const double a = particles.radius > 0 ? particles.radius : 0.5 * r0;
    cache::OcclusionParams p;
    p.samples = ambientOcclusion.samples;
    p.distance = ambientOcclusion.distance > 0 ? ambientOcclusion.distance : radius;
    p.extinction = kernels::sphereExtinction(radius, a);
    p.fromStepDensity = needsDensity();
    return p;
}

namespace {

std::array<double, 3> vec3(const json& j) {
    return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}

double number(const json& j, const std::string& key, double lo, double hi) {
    const double v = j.get<double>();
    if (!std::isfinite(v) || v < lo || v > hi) {
        std::ostringstream s;
        s << "'" << key << "' = " << v << " is outside [" << lo << ", " << hi << "]";
        throw plume::Error(s.str());
    }
    return v;
}

}  // namespace

std::string sceneToJson(const Scene& s) {
    json j;
    j["mode"] = renderModeName(s.mode);
    j["overlays"] = {{"timeLabel", s.overlays.timeLabel},
                     {"axes", s.overlays.axes},
                     {"outline", s.overlays.outline}};
    if (s.step) j["step"] = *s.step;
    const ParticleStyle& p = s.particles;
    j["particles"] = {
        {"radius", p.radius},
        {"radiusAttribute", p.radiusAttribute},
        {"colourAttribute", p.colourAttribute},
        {"colourRange", p.colourRange ? json(*p.colourRange) : json(nullptr)},
        {"autoRange", p.autoRange == AutoRange::Percentiles ? "percentiles" : "minmax"},
        {"colourMap", p.colourMap},
        {"tensorAttribute", p.tensorAttribute},
        {"shading", shadingName(p.shading)},
        {"pointSize", p.pointSize},
        {"legend", p.legend},
        {"colour", p.colour}};
    j["depthSilhouettes"] = {{"enabled", s.depthSilhouettes.enabled},
                             {"threshold", s.depthSilhouettes.threshold}};
    json cam = {{"azimuth", s.camera.azimuthDeg}, {"elevation", s.camera.elevationDeg},
                {"distance", s.camera.distance},  {"zoom", s.camera.zoom},
                {"fov", s.camera.fovDeg},         {"up", s.camera.up}};
    if (s.camera.target) cam["target"] = *s.camera.target;
    j["camera"] = cam;
    j["colourMap"] = s.colourMap;
    j["emphasis"] = {{"rhoMin", s.emphasis.rhoMin},
                     {"rhoMax", s.emphasis.rhoMax},
                     {"alpha1", s.emphasis.alpha1},
                     {"alpha2", s.emphasis.alpha2}};
    j["shading"] = shadingName(s.shading);
    j["silhouettes"] = {{"enabled", s.silhouettes}, {"threshold", s.silhouetteThreshold}};
    j["rayStep"] = s.rayStep;
    j["emptySpaceSkipping"] = s.emptySpaceSkipping;
    j["skipOpacity"] = s.skipOpacity;
    j["preintegration"] = s.preintegration;
    j["jitter"] = s.jitter;
    j["silhouetteRefine"] = s.silhouetteRefine;
    j["motion"] = {
        {"enabled", s.motion.enabled}, {"rayStep", s.motion.rayStep}, {"scale", s.motion.scale}};
    j["background"] = s.background;
    j["lightDirection"] = s.lightDirection;
    j["densityReference"] = s.densityReference ? json(*s.densityReference) : json(nullptr);
    const ArrowSettings& a = s.arrows;
    auto orNull = [](const std::optional<double>& v) { return v ? json(*v) : json(nullptr); };
    j["arrows"] = {{"enabled", a.enabled},
                   {"window", a.window},
                   {"minLength", orNull(a.minLength)},
                   {"threshold", orNull(a.threshold)},
                   {"minClusterSize", a.minClusterSize},
                   {"width", orNull(a.width)},
                   {"headSize", a.headSize},
                   {"colour", a.colour}};
    const AmbientOcclusion& ao = s.ambientOcclusion;
    j["ambientOcclusion"] = {{"enabled", ao.enabled},
                             {"samples", ao.samples},
                             {"distance", ao.distance},
                             {"strength", ao.strength}};
    return j.dump(2);
}

Scene sceneFromJson(const std::string& text, const std::string& where) {
    Scene s;
    std::string key;
    try {
        const json j = json::parse(text);
        if (!j.is_object()) throw plume::Error("the top level must be an object");
        for (const auto& [k, v] : j.items()) {
            key = k;
            if (k == "mode") {
                s.mode = parseRenderMode(v.get<std::string>());
            } else if (k == "step") {
                s.step = v.is_null() ? std::nullopt
                                     : std::optional(std::size_t(number(v, key, 0, 1e15)));
                if (s.step && double(*s.step) != v.get<double>())
                    throw plume::Error("must be a whole number");
            } else if (k == "overlays") {
                for (const auto& [ok, ov] : v.items()) {
                    key = "overlays." + ok;
                    if (ok == "timeLabel")
                        s.overlays.timeLabel = ov.get<bool>();
                    else if (ok == "axes")
                        s.overlays.axes = ov.get<bool>();
                    else if (ok == "outline")
                        s.overlays.outline = ov.get<bool>();
                    else
                        throw plume::Error("unknown key");
                }
            } else if (k == "particles") {
                ParticleStyle& p = s.particles;
                for (const auto& [pk, pv] : v.items()) {
                    key = "particles." + pk;
                    if (pk == "radius")
                        p.radius = number(pv, key, 0, 1e300);
                    else if (pk == "radiusAttribute")
                        p.radiusAttribute = pv.get<std::string>();
                    else if (pk == "colourAttribute")
                        p.colourAttribute = pv.get<std::string>();
                    else if (pk == "colourRange") {
                        if (pv.is_null())
                            p.colourRange.reset();
                        else {
                            const std::array<double, 2> r{number(pv.at(0), key, -1e300, 1e300),
                                                          number(pv.at(1), key, -1e300, 1e300)};
                            if (pv.size() != 2 || !(r[0] < r[1]))
                                throw plume::Error("expected [min, max] with min < max");
                            p.colourRange = r;
                        }
                    } else if (pk == "autoRange") {
                        const std::string a = pv.get<std::string>();
                        if (a != "percentiles" && a != "minmax")
                            throw plume::Error("expected \"percentiles\" or \"minmax\"");
                        p.autoRange =
                            a == "percentiles" ? AutoRange::Percentiles : AutoRange::MinMax;
                    } else if (pk == "colourMap") {
                        p.colourMap = pv.get<std::string>();
                        if (!p.colourMap.empty()) colourMap(p.colourMap);
                    } else if (pk == "tensorAttribute")
                        p.tensorAttribute = pv.get<std::string>();
                    else if (pk == "shading")
                        p.shading = parseShading(pv.get<std::string>());
                    else if (pk == "pointSize")
                        p.pointSize = number(pv, key, 1, 64);
                    else if (pk == "legend")
                        p.legend = pv.get<bool>();
                    else if (pk == "colour")
                        p.colour = vec3(pv);
                    else
                        throw plume::Error("unknown key");
                }
            } else if (k == "ambientOcclusion") {
                AmbientOcclusion& ao = s.ambientOcclusion;
                for (const auto& [ak, av] : v.items()) {
                    key = "ambientOcclusion." + ak;
                    if (ak == "enabled")
                        ao.enabled = av.get<bool>();
                    else if (ak == "samples")
                        ao.samples = int(number(av, key, 1, 1024));
                    else if (ak == "distance")
                        ao.distance = number(av, key, 0, 1e300);
                    else if (ak == "strength")
                        ao.strength = number(av, key, 0, 1);
                    else
                        throw plume::Error("unknown key");
                }
            } else if (k == "depthSilhouettes") {
                for (const auto& [dk, dv] : v.items()) {
                    key = "depthSilhouettes." + dk;
                    if (dk == "enabled")
                        s.depthSilhouettes.enabled = dv.get<bool>();
                    else if (dk == "threshold")
                        s.depthSilhouettes.threshold = number(dv, key, 0, 10);
                    else
                        throw plume::Error("unknown key");
                }
            } else if (k == "camera") {
                for (const auto& [ck, cv] : v.items()) {
                    key = "camera." + ck;
                    if (ck == "azimuth")
                        s.camera.azimuthDeg = number(cv, key, -1e6, 1e6);
                    else if (ck == "elevation")
                        s.camera.elevationDeg = number(cv, key, -89.9, 89.9);
                    else if (ck == "distance")
                        s.camera.distance = number(cv, key, 0, 1e300);
                    else if (ck == "zoom")
                        s.camera.zoom = number(cv, key, 1e-6, 1e6);
                    else if (ck == "fov")
                        s.camera.fovDeg = number(cv, key, 1, 170);
                    else if (ck == "target")
                        s.camera.target = cv.is_null() ? std::nullopt : std::optional(vec3(cv));
                    else if (ck == "up")
                        s.camera.up = vec3(cv);
                    else
                        throw plume::Error("unknown key");
                }
            } else if (k == "colourMap") {
                s.colourMap = v.get<std::string>();
                colourMap(s.colourMap);  // throws for an unknown name
            } else if (k == "emphasis") {
                for (const auto& [ek, ev] : v.items()) {
                    key = "emphasis." + ek;
                    if (ek == "rhoMin")
                        s.emphasis.rhoMin = number(ev, key, 0, 1);
                    else if (ek == "rhoMax")
                        s.emphasis.rhoMax = number(ev, key, 0, 1);
                    else if (ek == "alpha1")
                        s.emphasis.alpha1 = number(ev, key, 0, 1);
                    else if (ek == "alpha2")
                        s.emphasis.alpha2 = number(ev, key, 0, 1);
                    else
                        throw plume::Error("unknown key");
                }
                key = "emphasis";
                if (s.emphasis.rhoMin > s.emphasis.rhoMax)
                    throw plume::Error("rhoMin exceeds rhoMax");
            } else if (k == "shading") {
                s.shading = parseShading(v.get<std::string>());
            } else if (k == "silhouettes") {
                for (const auto& [sk, sv] : v.items()) {
                    key = "silhouettes." + sk;
                    if (sk == "enabled")
                        s.silhouettes = sv.get<bool>();
                    else if (sk == "threshold")
                        s.silhouetteThreshold = number(sv, key, 0, 1);
                    else
                        throw plume::Error("unknown key");
                }
            } else if (k == "rayStep") {
                s.rayStep = number(v, k, 0.01, 16);
            } else if (k == "emptySpaceSkipping") {
                s.emptySpaceSkipping = v.get<bool>();
            } else if (k == "skipOpacity") {
                s.skipOpacity = number(v, k, 0, 1);
            } else if (k == "preintegration") {
                s.preintegration = v.get<bool>();
            } else if (k == "jitter") {
                s.jitter = v.get<bool>();
            } else if (k == "silhouetteRefine") {
                s.silhouetteRefine = int(number(v, k, 1, 16));
                if (v.get<double>() != std::floor(v.get<double>()))
                    throw plume::Error("must be a whole number");
            } else if (k == "motion") {
                for (const auto& [mk, mv] : v.items()) {
                    key = "motion." + mk;
                    if (mk == "enabled")
                        s.motion.enabled = mv.get<bool>();
                    else if (mk == "rayStep")
                        s.motion.rayStep = number(mv, key, 0.01, 16);
                    else if (mk == "scale")
                        s.motion.scale = number(mv, key, 0.1, 1);
                    else
                        throw plume::Error("unknown key");
                }
            } else if (k == "background") {
                s.background = vec3(v);
            } else if (k == "lightDirection") {
                s.lightDirection = vec3(v);
            } else if (k == "densityReference") {
                s.densityReference =
                    v.is_null() ? std::nullopt : std::optional(number(v, k, 1e-300, 1e300));
            } else if (k == "arrows") {
                ArrowSettings& a = s.arrows;
                auto optional = [&](const json& x, double lo, double hi) {
                    return x.is_null() ? std::nullopt : std::optional(number(x, key, lo, hi));
                };
                for (const auto& [ak, av] : v.items()) {
                    key = "arrows." + ak;
                    if (ak == "enabled")
                        a.enabled = av.get<bool>();
                    else if (ak == "window")
                        a.window = std::size_t(number(av, key, 2, 64));
                    else if (ak == "minLength")
                        a.minLength = optional(av, 0, 1e300);
                    else if (ak == "threshold")
                        a.threshold = optional(av, 0, 1e300);
                    else if (ak == "minClusterSize")
                        a.minClusterSize = std::size_t(number(av, key, 1, 1e9));
                    else if (ak == "width")
                        a.width = optional(av, 1e-300, 1e300);
                    else if (ak == "headSize")
                        a.headSize = number(av, key, 1, 20);
                    else if (ak == "colour")
                        a.colour = vec3(av);
                    else
                        throw plume::Error("unknown key");
                    if ((ak == "window" || ak == "minClusterSize") &&
                        av.get<double>() != std::floor(av.get<double>()))
                        throw plume::Error("must be a whole number");
                }
            } else {
                throw plume::Error("unknown key");
            }
        }
    } catch (const std::exception& e) {
        throw plume::Error(where + (key.empty() ? "" : ": '" + key + "'") + ": " + e.what());
    }
    return s;
}

cache::ArrowParams arrowParams(const ArrowSettings& a, double radius) {
    cache::ArrowParams p;
    p.window = a.window;
    p.minLength = a.minLength.value_or(radius / 4);
    p.threshold = a.threshold.value_or(double(a.window) * (2 * radius) * (2 * radius));
    p.minClusterSize = a.minClusterSize;
    return p;
}

double arrowWidth(const ArrowSettings& a, double radius) {
    return a.width.value_or(radius / 3);
}

Scene whileMoving(const Scene& scene) {
    Scene s = scene;
    if (s.motion.enabled) s.rayStep = std::max(s.rayStep, s.motion.rayStep);
    return s;
}

Scene loadScene(const std::filesystem::path& path) {
    std::ifstream in(path);
    if (!in) throw plume::Error(path.string() + ": cannot open the scene file");
    std::stringstream ss;
    ss << in.rdbuf();
    return sceneFromJson(ss.str(), path.string());
}

void saveScene(const Scene& scene, const std::filesystem::path& path) {
    writeFileAtomically(path, sceneToJson(scene) + "\n", "the scene file");
}

}  // namespace plume::render
