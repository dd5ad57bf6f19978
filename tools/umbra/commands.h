/* commands.h -- the commands of the umbra program (render.c, info.c),
 * which main.c's table dispatches to. Each takes the whole argument list
 * (argv[1] the command, its options from argv[2]) and returns the exit
 * status. */
#ifndef UM_UMBRA_COMMANDS_H
#define UM_UMBRA_COMMANDS_H

int um_cmd_render(int argc, char **argv);
int um_cmd_demo(int argc, char **argv);
int um_cmd_info(int argc, char **argv);
int um_cmd_probe(int argc, char **argv);
int um_cmd_convert(int argc, char **argv);
int um_cmd_presets(int argc, char **argv);
int um_cmd_labels(int argc, char **argv);

#endif
