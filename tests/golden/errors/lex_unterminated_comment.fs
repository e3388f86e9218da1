/* a comment that never ends
human ako object;
