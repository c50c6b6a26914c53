from .cli import main, run  # noqa: F401  (main: the command itself, for tools that look for it)

if __name__ == "__main__":
    run()
