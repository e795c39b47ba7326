// info and diff: the Vulkan devices and what phonglab uses of them, and two images compared.
#include "cli/commands.h"
#include "cli/options.h"
#include "core/error.h"
#include "core/untrusted_text.h"
#include "render/effects.h"

#include <cstdio>
#include <cstdlib>

namespace pl::cli {

int info(int argc, char** argv) {
    if (wantsHelp(argc, argv)) {
        std::printf(
            "usage: phonglab info [SCENE] [--device NAME] [--validation] [--noperspective-path P]\n\n"
            "Lists the Vulkan devices, the one phonglab chooses, and the features it uses; with SCENE,\n"
            "also the scene's effect set: what its specialized pipelines evaluate.\n");
        return 0;
    }
    Args a = parse(argc, argv, {"--device", "--noperspective-path"}, {"--validation"});
    if (a.positional.size() > 1) throw Usage("takes at most one SCENE");
    if (a.positional.size() == 1) {
        Scene scene = loadFor(a);
        std::printf("scene %s: %zu triangles, %zu materials\n", printable(a.positional[0]).c_str(),
                    scene.triangleCount(), scene.materials.size() - 1);
        std::printf("camera: %s\n",
                    scene.hasCamera ? "the file's" : "the framing camera (the file has none)");
        std::printf("lights:%s\n", scene.defaultLights ? " phonglab's default rig (the file has none)" : "");
        for (const Light& l : scene.lights)
            std::printf("  %s: %s\n", printable(l.name).c_str(),
                        l.type == LightType::Point  ? "point"
                        : l.type == LightType::Spot ? "spot"
                                                    : "directional");
        std::printf("effects:\n%s", describe(effectsOf(scene)).c_str());
    }
    std::printf("devices:\n");
    for (const DeviceInfo& d : listDevices())
        std::printf("  %s (%s, Vulkan %u.%u.%u, %s)\n", d.name.c_str(), deviceTypeName(d.type),
                    VK_API_VERSION_MAJOR(d.apiVersion), VK_API_VERSION_MINOR(d.apiVersion),
                    VK_API_VERSION_PATCH(d.apiVersion), d.driver.c_str());
    Context ctx;
    createContext(ctx, contextOptions(a));
    std::printf("chosen: %s (%s)\n", ctx.properties.deviceName, ctx.driverName.c_str());
    std::printf("validation: %s\n", ctx.validation ? "on" : "off");
    std::printf("noperspective: %s\n",
                noperspectiveBySmooth(ctx, noperspectivePath(a))
                    ? "carried by smooth as q*w and w, divided per fragment (this driver's clipper gets the "
                      "qualifier wrong; --noperspective-path qualifier shows it)"
                    : "the qualifier itself");
    std::printf("features used:");
    for (const std::string& f : ctx.featuresUsed)
        std::printf(" %s;", f.c_str());
    std::printf("\nfeatures lacking:%s\n", ctx.featuresLacking.empty() ? " none" : "");
    for (const std::string& f : ctx.featuresLacking)
        std::printf("  %s\n", f.c_str());
    std::printf("max lights: %d, lighting uniform block: %zu bytes (device limit %u)\n", PL_MAX_LIGHTS,
                sizeof(gpu::LightData) * PL_MAX_LIGHTS, ctx.properties.limits.maxUniformBufferRange);
    if (const char* threads = std::getenv("LP_NUM_THREADS")) std::printf("LP_NUM_THREADS: %s\n", threads);
    destroyContext(ctx);
    checkValidation(ctx);
    return 0;
}

int diff(int argc, char** argv) {
    if (wantsHelp(argc, argv)) {
        std::printf(
            "usage: phonglab diff A B [--max-diff N] [--max-pixels N]\n\n"
            "Compares two images of the same size (PNG or PFM, mixed allowed). A pixel differs when any\n"
            "channel differs by more than --max-diff; the command fails (exit 1) when more than\n"
            "--max-pixels pixels differ.\n\n"
            "  --max-diff N    per-channel limit: 8-bit steps (0..255) when both are PNG, else linear\n"
            "                  float (default 0)\n"
            "  --max-pixels N  how many pixels may differ (default 0)\n");
        return 0;
    }
    Args a = parse(argc, argv, {"--max-diff", "--max-pixels"}, {});
    if (a.positional.size() != 2) throw Usage("expects two images A and B");
    Image x = readImage(a.positional[0]), y = readImage(a.positional[1]);
    if (x.width != y.width || x.height != y.height)
        throw Error(a.positional[1] + ": size " + std::to_string(y.width) + "x" + std::to_string(y.height) +
                    " differs from " + a.positional[0] + "'s " + std::to_string(x.width) + "x" +
                    std::to_string(x.height));
    bool eightBit = !isPfm(a.positional[0]) && !isPfm(a.positional[1]);
    double maxDiff = realOption(a, "--max-diff", 0.0, 0.0);
    long long maxPixels = countOption(a, "--max-pixels", 0, 0);
    // In 8-bit mode the limit is in steps; half a step of slack absorbs the /255 rounding of the decode.
    double limit = eightBit ? (maxDiff + 0.5) / 255.0 : maxDiff;
    DiffStats s = diffImages(x, y, limit);
    std::printf("%zu of %zu pixels differ by more than %g%s; max %g%s, mean %g, PSNR %.2f dB\n", s.over,
                s.compared, maxDiff, eightBit ? " steps" : "", eightBit ? s.maxAbs * 255.0 : s.maxAbs,
                eightBit ? " steps" : "", s.meanAbs, s.psnr);
    if ((long long)s.over > maxPixels) {
        std::fprintf(stderr, "phonglab: %s and %s differ: %zu pixels over the limit (at most %lld allowed)\n",
                     a.positional[0].c_str(), a.positional[1].c_str(), s.over, maxPixels);
        return 1;
    }
    return 0;
}

} // namespace pl::cli
