/* SPDX-License-Identifier: GPL-3.0-or-later */
#ifndef HORMODULAR_FIRMWARE_UART_H
#define HORMODULAR_FIRMWARE_UART_H

#include <stdint.h>

void uart_init(void); /* 57600 8N1, receive interrupt into a ring buffer */
int uart_read(void);  /* next received byte, or -1 */
void uart_write(uint8_t byte);
void uart_write_all(const uint8_t* bytes, uint8_t count);
uint8_t uart_read_pending(void); /* a byte is waiting (call with interrupts off before sleeping) */

#endif
