"""The include check (scripts/check_layers.py) on copies of the tree with planted violations:
it must pass the tree as it is and refuse an upward include, an include between two units, and
a source file outside every library's folder, naming the file, the line and the rule."""
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

SOURCE = os.environ.get("RTSIM_SOURCE_DIR",
                        os.path.normpath(os.path.join(os.path.dirname(__file__), "..", "..")))
CHECK = os.path.join(SOURCE, "scripts", "check_layers.py")


def copy_tree(dst):
    """The tree's sources and layers.json (no build outputs)."""
    def ignore(d, names):
        return [n for n in names if n in (".git", "build", "out", ".cache")
                or (os.path.isfile(os.path.join(d, n))
                    and not n.endswith((".h", ".hpp", ".cpp", ".inl", ".json")))]
    shutil.copytree(SOURCE, dst, ignore=ignore, dirs_exist_ok=True)


def run_check(root):
    p = subprocess.run([sys.executable, CHECK, "--root", root], capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr


def plant(root, path, line):
    """Add `line` after the first #include of root/path (or as a new file)."""
    full = os.path.join(root, path)
    if not os.path.exists(full):
        os.makedirs(os.path.dirname(full), exist_ok=True)
        with open(full, "w") as f:
            f.write(line + "\n")
        return
    with open(full) as f:
        lines = f.readlines()
    i = next(k for k, l in enumerate(lines) if l.startswith("#include"))
    lines.insert(i + 1, line + "\n")
    with open(full, "w") as f:
        f.writelines(lines)
    return i + 2


class CheckLayers(unittest.TestCase):
    def setUp(self):
        self.root = tempfile.mkdtemp(prefix="rtsim-layers-")
        copy_tree(self.root)

    def tearDown(self):
        shutil.rmtree(self.root, ignore_errors=True)

    def test_tree_passes(self):
        status, out = run_check(self.root)
        self.assertEqual(status, 0, out)

    def test_upward_include_refused(self):
        line = plant(self.root, "memory/cache.h", '#include "sim/chip/chip.h"')
        status, out = run_check(self.root)
        self.assertEqual(status, 1, out)
        self.assertIn(f"memory/cache.h:{line}: includes sim/chip/chip.h, of rtsim_chip", out)
        self.assertIn("rtsim_memory (memory/) may include only", out)

    def test_unit_including_another_unit_refused(self):
        plant(self.root, "traversal_unit/list_unit.cpp",
              '#include "intersection_unit/intersection_unit.h"')
        status, out = run_check(self.root)
        self.assertEqual(status, 1, out)
        self.assertIn("includes intersection_unit/intersection_unit.h, of rtsim_intersection_unit",
                      out)

    def test_report_including_study_refused(self):
        plant(self.root, "sim/report/report_html.cpp", '#include "sim/study/sweep_spec.h"')
        status, out = run_check(self.root)
        self.assertEqual(status, 1, out)
        self.assertIn("of rtsim_study (sim/study/); rtsim_report (sim/report/)", out)

    def test_file_outside_every_library_refused(self):
        plant(self.root, "sim/stray.cpp", "int stray = 0;")
        status, out = run_check(self.root)
        self.assertEqual(status, 1, out)
        self.assertIn("sim/stray.cpp: in no library's folder", out)

    def test_downward_and_test_includes_pass(self):
        plant(self.root, "sim/run/stats_json.cpp", '#include "memory/cache.h"')
        plant(self.root, "tests/cli/cli_test.cpp", '#include "sim/chip/chip.h"')
        status, out = run_check(self.root)
        self.assertEqual(status, 0, out)


if __name__ == "__main__":
    unittest.main()
