// skullcut [FILE] and skullcut workbench [FILE] [options]: the interactive workbench (needs a display).

#include <cstdio>
#include <filesystem>

#include "cli.h"
#include "haptic/device_registry.h"
#include "workbench.h"

namespace app {
namespace {

const char* kUsage =
    "usage: skullcut workbench [INPUT] [--iso V|auto] [--series N|UID] [--size WxH] [--autosave PLAN]\n"
    "                          [--restore|--fresh]\n"
    "                          [--status JSON] [--screenshots DIR] [--frames N] [--device NAME]\n"
    "  The interactive workbench: grab, plane and blade tools, the scene, the last cut's report, undo and\n"
    "  redo, plans, glTF and STL export. `skullcut` alone opens it on the default skull, `skullcut FILE` on\n"
    "  a mesh, a CT volume or DICOM folder (with --iso, and --series as for skullcut mesh), a plan (.json) or\n"
    "  a scene (.glb). F1 in the window lists the keys.\n"
    "  --autosave PLAN   where the plan is saved after every step (default: INPUT.autosave.json beside the\n"
    "                    input, or in the cache for named inputs); the next start offers to restore it\n"
    "  --restore, --fresh  answer that question in advance\n"
    "  --status JSON     write the fragments after every step (for scripts)\n"
    "  --screenshots DIR where F12 writes screenshot-N.png (default .)\n"
    "  --frames N        draw N frames, then exit (prints the median frame time and the servo's figures)\n"
    "  --device NAME     the haptic device the 1 kHz servo loop runs on: mouse (default: the cursor is the\n"
    "                    device point), null (no device), spacemouse (3Dconnexion, hidapi), touch (3D Systems\n"
    "                    Touch), falcon (Novint Falcon), plugin:PATH.so (a lab's own arm: a shared library with\n"
    "                    the C interface of haptic/device_plugin.h; $SKULLCUT_PLUGIN_CONFIG goes to its open()).\n"
    "                    One that is not there (not plugged in, not in this build, a plugin refused) falls back\n"
    "                    to the mouse; the status line and stderr say why\n";

int run(const std::vector<std::string>& argv) {
  const Args args("workbench", argv,
                  {"--iso", "--series", "--size", "--autosave", "--status", "--screenshots", "--frames", "--device"},
                  {"--restore", "--fresh"});
  WorkbenchOptions o;
  if (!args.positionals().empty()) o.input = args.positional(0, "INPUT");
  if (args.positionals().size() > 1) throw UsageError("workbench: one INPUT only");
  o.isoAuto = args.value("--iso") == "auto";
  if (!o.isoAuto) o.iso = args.number("--iso", 0.0);
  o.series = args.value("--series").value_or("");
  if (auto size = args.value("--size")) {
    char x = 0;
    if (std::sscanf(size->c_str(), "%d%c%d", &o.width, &x, &o.height) != 3 || x != 'x' || o.width < 320 ||
        o.height < 240 || o.width > 8192 || o.height > 8192)
      throw UsageError("workbench: --size wants WxH, at least 320x240");
  }
  o.autosave = args.value("--autosave").value_or("");
  o.status = args.value("--status").value_or("");
  o.screenshotDir = args.value("--screenshots").value_or(".");
  o.frames = args.integer("--frames", 0);
  if (o.frames < 0) throw UsageError("workbench: --frames wants a count");
  o.device = args.value("--device").value_or("mouse");
  if (!haptic::isDeviceName(o.device)) {
    std::string names;
    for (const std::string& d : haptic::deviceNames()) names += d + ", ";
    throw UsageError("workbench: unknown --device '" + o.device + "' (" + names + "plugin:PATH.so)");
  }
  if (args.flag("--restore") && args.flag("--fresh")) throw UsageError("workbench: --restore or --fresh, not both");
  if (args.flag("--restore")) o.restore = WorkbenchOptions::Restore::Yes;
  if (args.flag("--fresh")) o.restore = WorkbenchOptions::Restore::No;
  if (!o.status.empty()) std::filesystem::remove(o.status);
  return runWorkbench(o);
}

const RegisterVerb kRegister({"workbench", "the interactive workbench (also: skullcut, skullcut FILE)", kUsage, run});

}  // namespace
}  // namespace app
