"""The floor under every layer: files written atomically and confined to a command's folder,
YAML read with limits, names made safe for folders, the program's own paths, and tensor files
read without unpickling. It imports nothing of the program; ``sim``, ``agents`` and ``app``
all stand on it."""
