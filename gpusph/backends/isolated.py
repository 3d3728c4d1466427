"""The child process of ``gpusph.backends.run_setup``: python -m gpusph.backends.isolated CALL RESULT, where CALL
holds a pickled (function, args) and RESULT receives (True, function(*args)) or (False, the exception)."""

import pickle
import sys


def main(given: str, returned: str) -> None:
    with open(given, "rb") as f:
        function, args = pickle.load(f)
    try:
        result = (True, function(*args))
    except Exception as error:  # handed to the parent, which raises it
        result = (False, error)
    with open(returned, "wb") as f:
        pickle.dump(result, f)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
