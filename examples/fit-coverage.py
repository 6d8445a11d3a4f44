"""How often vdsim fit's 95% intervals cover the truth, end to end.

Makes N noisy copies of the drive of examples/synthetic-drive-source.toml
(Ca = 150000 / 240000 N/rad; every other sample, 10 ms, 40 s), each with its
own AR(1) sensor noise of correlation 0.99 on r (0.003 rad/s) and ay
(0.08 m/s^2), fits Ca.front and Ca.rear to each with
examples/synthetic-drive.toml's [log] from the handout's start, and prints
how often value +- 1.96 std_error (HAC) and +- 1.96 std_error_independent
(textbook) hold the truth, with the estimates' spread and the mean errors.

    cargo build --release
    python3 examples/fit-coverage.py 200     # about a minute on 2 cores

Everything goes into a temporary folder.
"""
import csv, json, math, os, random, statistics, subprocess, sys, tempfile

N = int(sys.argv[1]) if len(sys.argv) > 1 else 50
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
V = os.path.join(ROOT, "target", "release", "vdsim")
TRUTH = {"vehicle.Ca.front": 150000.0, "vehicle.Ca.rear": 240000.0}

with tempfile.TemporaryDirectory() as tmp:
    subprocess.run([V, "run", os.path.join(ROOT, "examples/synthetic-drive-source.toml"), "--plot", "none",
                    "--out", os.path.join(tmp, "source")], check=True, stdout=subprocess.DEVNULL)
    rows = list(csv.DictReader(open(os.path.join(tmp, "source", "history.csv"))))[::2]
    cfg = open(os.path.join(ROOT, "examples/synthetic-drive.toml")).read()
    cfg = cfg.replace('file = "synthetic-drive.mat"', 'file = "log.csv"')
    cover = {k: [0, 0] for k in TRUTH}
    values = {k: [] for k in TRUTH}
    errors = {k: [] for k in TRUTH}
    for seed in range(N):
        rnd = random.Random(seed)
        d = os.path.join(tmp, f"s{seed}")
        os.makedirs(d)
        x, rho = [0.0, 0.0], 0.99
        s = math.sqrt(1 - rho * rho)
        with open(os.path.join(d, "log.csv"), "w") as f:
            f.write("time_s,deltaRoadwheels_rad,vx_mps,r_radps,ay_mps2\n")
            for r in rows:
                x[0] = rho * x[0] + s * rnd.gauss(0, 1)
                x[1] = rho * x[1] + s * rnd.gauss(0, 1)
                f.write(f"{r['t']},{r['delta_lf']},{r['Ux']},{float(r['r']) + 0.003 * x[0]},"
                        f"{float(r['ay']) + 0.08 * x[1]}\n")
        open(os.path.join(d, "fit.toml"), "w").write(cfg)
        subprocess.run([V, "fit", os.path.join(d, "fit.toml"), "--param", "vehicle.Ca.front", "--param",
                        "vehicle.Ca.rear", "--target", "r", "--target", "ay", "--plot", "none", "--out",
                        os.path.join(d, "out")], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        fit = json.load(open(os.path.join(d, "out", "fit.json")))
        for k, t in TRUTH.items():
            p = fit["params"][k]
            values[k].append(p["value"])
            errors[k].append(p["std_error"])
            cover[k][0] += abs(p["value"] - t) <= 1.96 * p["std_error"]
            cover[k][1] += abs(p["value"] - t) <= 1.96 * p["std_error_independent"]
    for k in TRUTH:
        print(f"{k}: the HAC 95% intervals cover the truth in {cover[k][0]}/{N}, the textbook ones in "
              f"{cover[k][1]}/{N}; the estimates' spread {statistics.pstdev(values[k]):.0f}, "
              f"the mean HAC error {statistics.mean(errors[k]):.0f} N/rad")
