"""The app's frame: the game loop, the scene stack, events, the window, modal windows,
keys and the overlays drawn over every scene. Nothing here imports a scene."""
