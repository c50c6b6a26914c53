from .cli import main, run  # noqa: F401  (main: what `python -m sketchify` runs, for tools that look)

if __name__ == "__main__":
    run()
