# apps/README.md's Python examples and apps/plan_and_plot.py run as written.
import os
import re
import subprocess
import sys

from conftest import SOURCE


def readme_python_blocks():
    text = (SOURCE / "apps" / "README.md").read_text()
    section = text.split("## Python", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"```python\n(.*?)```", section, re.S)


def test_every_python_example_of_the_readme_runs(tmp_path):
    blocks = readme_python_blocks()
    assert len(blocks) >= 2
    for i, code in enumerate(blocks):
        script = tmp_path / f"readme_{i}.py"
        script.write_text(code)
        r = subprocess.run([sys.executable, str(script)], cwd=SOURCE, capture_output=True, text=True, env=os.environ)
        assert r.returncode == 0, f"apps/README.md Python example {i} failed:\n{code}\n{r.stderr}"


def test_plan_and_plot_writes_the_profile_png(tmp_path):
    png = tmp_path / "profile.png"
    r = subprocess.run([sys.executable, str(SOURCE / "apps" / "plan_and_plot.py"), "--max-candidates", "300",
                        "--out", str(png)], capture_output=True, text=True, env=os.environ)
    assert r.returncode == 0, r.stderr
    assert "min TVMMP" in r.stdout
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000
    bad = subprocess.run([sys.executable, str(SOURCE / "apps" / "plan_and_plot.py"), "--task", "juggle",
                          "--out", str(tmp_path / "x.png")], capture_output=True, text=True, env=os.environ)
    assert bad.returncode == 2 and "unknown task 'juggle'" in bad.stderr
    assert not (tmp_path / "x.png").exists()
