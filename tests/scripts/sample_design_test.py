"""bench/sample_design on a real frame: with the tiles' own shares as the auxiliary the design
and estimator are exact on every seed (the oracle holds no context error), with the golden
packet work (the design's) and the golden work they give finite errors and intervals for every
seed, and bad input is an error naming the
file, with nothing written."""
import json
import os
import subprocess
import tempfile
import unittest

RTSIM = os.environ["RTSIM_BINARY"]
DESIGN = os.environ["SAMPLE_DESIGN_BINARY"]


class SampleDesign(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.full = os.path.join(cls.tmp.name, "full")
        subprocess.run([RTSIM, "run", "cornell", "--width", "256", "--height", "256",
                        "--fidelity", "tlm", "--sample", "1/1", "--out", cls.full],
                       check=True, capture_output=True)
        cls.stats = os.path.join(cls.full, "stats.json")

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def design(self, *args):
        out = os.path.join(self.tmp.name, "runs.json")
        p = subprocess.run([DESIGN, self.stats, "--seeds", "6", "--json", out, *args],
                           capture_output=True, text=True)
        self.assertEqual(p.returncode, 0, p.stderr)
        with open(out) as f:
            return json.load(f), p.stdout

    def test_the_shares_as_auxiliary_are_exact(self):
        runs, text = self.design("--aux", "shares")
        self.assertEqual(len(runs), 6, text)
        for r in runs:
            self.assertLess(abs(r["error"]), 1e-6)  # the run's cycles are whole
            self.assertLess(r["rendered"], 0.5)

    def test_the_golden_auxiliaries_give_finite_errors_and_intervals(self):
        for aux in ("golden_packet_work", "chip_packet_work", "golden_work"):
            runs, text = self.design("--aux", aux)
            self.assertEqual(len(runs), 6, text)
            errors = [abs(r["error"]) for r in runs]
            self.assertTrue(all(e == e and e < 1.0 for e in errors), errors)
            self.assertGreater(max(errors), 0.0)  # not the oracle's own auxiliary
            self.assertTrue(all(0 < r["half_width"] < 10 for r in runs))
            self.assertIn("all", text)

    def test_bad_input_is_an_error(self):
        sampled = os.path.join(self.tmp.name, "sampled")
        subprocess.run([RTSIM, "run", "cornell", "--width", "256", "--height", "256",
                        "--fidelity", "tlm", "--sample", "1/16", "--out", sampled],
                       check=True, capture_output=True)
        bad = os.path.join(self.tmp.name, "bad.json")
        with open(bad, "w") as f:
            f.write("{")
        out = os.path.join(self.tmp.name, "never.json")
        for path, message in ((os.path.join(sampled, "stats.json"), "fraction_rendered"),
                              (bad, "not JSON"), (os.path.join(self.tmp.name, "none"),
                                                  "cannot be read")):
            p = subprocess.run([DESIGN, self.stats, path, "--json", out],
                               capture_output=True, text=True)
            self.assertEqual(p.returncode, 1)
            self.assertIn(path, p.stderr)
            self.assertIn(message, p.stderr)
            self.assertFalse(os.path.exists(out))


if __name__ == "__main__":
    unittest.main()
