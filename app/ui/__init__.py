"""The app's screen pieces that know no scene and no game: the theme, text, layout, panels,
plots, forms, dialogs, the maze view and the wording."""
