"""The app's scenes: menu, maze editor, live training, replay of test episodes."""
