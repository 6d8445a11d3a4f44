"""Python against the CLI, each ratio measured in the same run:
vdsim.run on the built-in default against the CLI process (--plot none),
vdsim.sweep against `vdsim sweep` (120 runs), Simulator.step steps/s, and the
distributed sweep on a local Dask cluster of 2 worker processes against the
local sweep. Run from the repository root after `cargo build --release -p
vdsim-cli` and `pip install "./crates/vdsim-py[distributed]"`:

    python crates/vdsim-py/benches/python_vs_cli.py
"""
import os, time, subprocess, statistics, vdsim
def main():
    V=os.environ.get('VDSIM_BIN', 'target/release/vdsim')
    def best(f, n):
        ts=[]
        for _ in range(n):
            t=time.perf_counter(); f(); ts.append(time.perf_counter()-t)
        return min(ts), statistics.median(ts)
    py = best(lambda: vdsim.run(None), 20)
    cli = best(lambda: subprocess.run([V,'run','--plot','none','--out','/tmp/bench-out'],check=True,capture_output=True), 20)
    print(f"run default: python {py[0]*1e3:.2f} ms (median {py[1]*1e3:.2f}), cli process {cli[0]*1e3:.2f} ms (median {cli[1]*1e3:.2f}); ratio {cli[0]/py[0]:.2f}")
    vary={'simulation.speed':list(range(10,40)),'driver.deltaf_deg':[1,2,3,4]}
    n=120
    psw=best(lambda: vdsim.sweep('examples/hw1-fiala.toml', vary=vary), 3)
    csw=best(lambda: subprocess.run([V,'sweep','examples/hw1-fiala.toml','--vary','simulation.speed=10:1:39','--vary','driver.deltaf_deg=1,2,3,4','--out','/tmp/bench-sw'],check=True,capture_output=True), 3)
    print(f"sweep {n} runs: python {n/psw[0]:.0f} runs/s, cli {n/csw[0]:.0f} runs/s; ratio {psw[0]/csw[0]:.2f}")
    sim=vdsim.Simulator('examples/hw1-fiala.toml')
    sim.reset()
    t=time.perf_counter(); N=20000
    for _ in range(N): sim._stepper.step(0.02, None)
    raw=N/(time.perf_counter()-t)
    sim.reset(); t=time.perf_counter()
    for _ in range(N): sim.step(steer=0.02)
    full=N/(time.perf_counter()-t)
    print(f"step from python: {full:.0f} steps/s with dict observations, {raw:.0f} steps/s raw")
    from dask.distributed import LocalCluster, Client
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c, Client(c) as cl:
        vdsim.distributed.sweep(cl, 'examples/hw1-fiala.toml', vary={'simulation.speed':[10]}, chunk=1)
        d=best(lambda: vdsim.distributed.sweep(cl, 'examples/hw1-fiala.toml', vary=vary, chunk=30), 3)
        print(f"distributed sweep {n} runs, 2 workers, chunk 30: {n/d[0]:.0f} runs/s ({d[0]/psw[0]:.2f} x the local sweep's time)")

if __name__ == "__main__":
    main()
